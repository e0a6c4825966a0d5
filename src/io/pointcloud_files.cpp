#include "debias/io/pointcloud_files.hpp"

#include <pcl/common/io.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include "debias/base/error.hpp"

namespace debias::io {

namespace {

// PCL trusts the header it parsed: a blob whose data is shorter than its points, or whose
// fields reach past a point, would be read out of bounds by fromPCLPointCloud2.
bool consistent(const pcl::PCLPointCloud2& blob) {
  const std::uint64_t step = blob.point_step;
  if (step == 0 || static_cast<std::uint64_t>(blob.row_step) < step * blob.width) return false;
  if (static_cast<std::uint64_t>(blob.row_step) * blob.height > blob.data.size()) return false;
  for (const auto& f : blob.fields) {
    const std::uint64_t size = pcl::getFieldSize(f.datatype);
    if (size == 0 || f.offset + size * std::max<std::uint64_t>(1, f.count) > step) return false;
  }
  return true;
}

// PCL allocates the point count of any WIDTH, HEIGHT or POINTS line before reading (16 GB for
// "POINTS 1000000000" in a 300-byte file): no count may exceed the file's size in bytes.
void check_declared_counts(const std::filesystem::path& path, std::uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  for (std::string line; std::getline(in, line) && line.rfind("DATA", 0) != 0;) {
    for (const char* key : {"WIDTH", "HEIGHT", "POINTS"}) {
      if (line.rfind(key, 0) != 0) continue;
      const unsigned long long n = std::strtoull(line.c_str() + std::strlen(key), nullptr, 10);
      if (n > file_size) {
        throw InputError("point cloud file '" + path.string() + "': '" + key + " " + std::to_string(n) +
                         "' is more than its " + std::to_string(file_size) + " bytes can hold");
      }
    }
  }
}

// PCL 1.13 trusts a PCD header (segfaults found by the fuzz test): the header is read and its
// sizes checked against the file first.
void check_pcd_sizes(const std::filesystem::path& path) {
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  const std::uint64_t file_size = std::filesystem::file_size(path);
  check_declared_counts(path, file_size);
  pcl::PCDReader reader;
  if (reader.readHeader(path.string(), header, origin, orientation, version, data_type, data_idx) < 0) {
    throw InputError("point cloud file '" + path.string() + "': not a valid PCD header");
  }
  // PCL also crashes reading a header it parsed to no fields or no points.
  if (header.fields.empty() || std::uint64_t{header.width} * header.height == 0) {
    throw InputError("point cloud file '" + path.string() + "': its header declares no fields or no points");
  }
  // The point size recomputed in 64 bits: SIZE x COUNT can overflow PCL's 32-bit point_step.
  std::uint64_t elements_per_point = 0, point_bytes = 0;
  for (const auto& f : header.fields) {
    elements_per_point += f.count;
    point_bytes += std::uint64_t{f.count} * pcl::getFieldSize(f.datatype);
  }
  const std::uint64_t points = std::uint64_t{header.width} * header.height;
  if (point_bytes != header.point_step) {
    throw InputError("point cloud file '" + path.string() + "': its header's SIZE and COUNT declare " +
                     std::to_string(point_bytes) + " bytes a point, more than a PCD point can have");
  }
  if (data_type == 0) {
    // ascii: PCL allocates what the header declares, so each value must take at least two bytes.
    if (points * elements_per_point * 2 > file_size) {
      throw InputError("point cloud file '" + path.string() + "' is truncated: its header declares " +
                       std::to_string(points) + " points of " + std::to_string(elements_per_point) + " values in " +
                       std::to_string(file_size) + " bytes");
    }
    return;
  }
  const std::uint64_t declared = std::uint64_t{header.point_step} * header.width * header.height;
  std::uint64_t needed = data_idx + declared;
  if (data_type == 2) {  // binary_compressed: two uint32 sizes, then the compressed bytes
    std::uint32_t sizes[2] = {0, 0};
    std::ifstream in(path, std::ios::binary);
    in.seekg(data_idx);
    in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
    if (!in || sizes[1] != declared)
      needed = std::numeric_limits<std::uint64_t>::max();
    else
      needed = data_idx + sizeof sizes + sizes[0];
  }
  if (needed > file_size) {
    throw InputError("point cloud file '" + path.string() + "' is truncated: its header declares " +
                     std::to_string(header.width * header.height) + " points of " + std::to_string(header.point_step) +
                     " bytes, the file has " + std::to_string(file_size) + " bytes");
  }
}

pcl::PCLPointCloud2 load_blob(const std::filesystem::path& path) {
  pcl::PCLPointCloud2 blob;
  const auto ext = path.extension().string();
  int rc = -1;
  try {
    if (ext == ".pcd") {
      check_pcd_sizes(path);
      rc = pcl::io::loadPCDFile(path.string(), blob);
    } else if (ext == ".ply") {
      rc = pcl::io::loadPLYFile(path.string(), blob);
    } else {
      throw InputError("point cloud file '" + path.string() + "': unknown extension (expected .pcd or .ply)");
    }
  } catch (const InputError&) {
    throw;
  } catch (const pcl::PCLException& e) {
    throw InputError("point cloud file '" + path.string() + "' could not be parsed by PCL: " + e.detailedMessage());
  } catch (const std::exception& e) {  // PCL's parsers also throw std::out_of_range and the like
    throw InputError("point cloud file '" + path.string() + "' could not be parsed by PCL: " + e.what());
  }
  if (rc < 0) throw InputError("point cloud file '" + path.string() + "' could not be parsed by PCL");
  if (!consistent(blob)) {
    throw InputError("point cloud file '" + path.string() + "': its header does not match its data (" +
                     std::to_string(blob.width) + " x " + std::to_string(blob.height) + " points of " +
                     std::to_string(blob.point_step) + " bytes, " + std::to_string(blob.data.size()) + " bytes)");
  }
  return blob;
}

}  // namespace

DecodedCloud read_point_cloud_fields(const std::filesystem::path& path, const PointTimeOptions& times) {
  if (!std::filesystem::exists(path)) throw InputError("point cloud file '" + path.string() + "' does not exist");
  const pcl::PCLPointCloud2 blob = load_blob(path);
  CloudLayout layout;
  layout.width = blob.width;
  layout.height = blob.height;
  layout.point_step = blob.point_step;
  layout.row_step = blob.row_step;
  layout.big_endian = blob.is_bigendian != 0;
  for (const auto& f : blob.fields) layout.fields.push_back({f.name, f.offset, f.datatype, f.count});
  return decode_cloud(layout, blob.data.data(), blob.data.size(), "point cloud file '" + path.string() + "'", times);
}

Scan read_point_cloud_file(const std::filesystem::path& path) {
  PointTimeOptions no_times;
  no_times.enabled = false;
  return read_point_cloud_fields(path, no_times).scan;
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
