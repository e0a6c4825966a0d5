#include "debias/io/pointcloud_files.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>

#include "debias/io/error.hpp"

namespace debias::io {

Scan read_point_cloud_file(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError("point cloud file '" + path.string() + "' does not exist");
  pcl::PCLPointCloud2 blob;
  const auto ext = path.extension().string();
  int rc = -1;
  if (ext == ".pcd") {
    rc = pcl::io::loadPCDFile(path.string(), blob);
  } else if (ext == ".ply") {
    rc = pcl::io::loadPLYFile(path.string(), blob);
  } else {
    throw InputError("point cloud file '" + path.string() + "': unknown extension (expected .pcd or .ply)");
  }
  if (rc < 0) throw InputError("point cloud file '" + path.string() + "' could not be parsed by PCL");
  bool has_intensity = false;
  for (const auto& f : blob.fields) has_intensity = has_intensity || f.name == "intensity";
  Scan scan;
  auto keep = [&](float x, float y, float z, float i) {
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(i)) {
      scan.points.push_back({x, y, z, i});
    } else {
      ++scan.dropped_nonfinite;
    }
  };
  if (has_intensity) {
    pcl::PointCloud<pcl::PointXYZI> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    scan.points.reserve(cloud.size());
    for (const auto& p : cloud) keep(p.x, p.y, p.z, p.intensity);
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    scan.points.reserve(cloud.size());
    for (const auto& p : cloud) keep(p.x, p.y, p.z, 0.0F);
  }
  return scan;
}

void write_pcd(const std::filesystem::path& path, const Scan& scan) {
  pcl::PointCloud<pcl::PointXYZI> cloud;
  cloud.reserve(scan.points.size());
  for (const auto& p : scan.points) {
    pcl::PointXYZI q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.intensity = p.reflectance;
    cloud.push_back(q);
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  if (pcl::io::savePCDFileBinary(path.string(), cloud) < 0) {
    throw std::runtime_error("cannot write PCD '" + path.string() + "'");
  }
}

}  // namespace debias::io
