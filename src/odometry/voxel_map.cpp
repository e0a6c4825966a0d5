#include "debias/odometry/voxel_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace debias::odometry {

VoxelMap::VoxelMap(double voxel_size, int max_points_per_voxel, double min_point_distance)
    : voxel_size_(voxel_size),
      max_points_(max_points_per_voxel),
      min_distance2_(min_point_distance * min_point_distance) {}

Eigen::Vector3i VoxelMap::key(const Eigen::Vector3d& p) const { return (p / voxel_size_).array().floor().cast<int>(); }

void VoxelMap::add(const std::vector<MapPoint>& points) {
  for (const MapPoint& mp : points) {
    auto& voxel = voxels_[key(mp.position)];
    if (static_cast<int>(voxel.size()) >= max_points_) continue;
    const bool crowded = std::any_of(voxel.begin(), voxel.end(), [&](const MapPoint& o) {
      return (o.position - mp.position).squaredNorm() < min_distance2_;
    });
    if (!crowded) voxel.push_back(mp);
  }
}

void VoxelMap::remove_far(const Eigen::Vector3d& origin, double max_range) {
  const double r2 = max_range * max_range;
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    if (it->second.empty() || (it->second.front().position - origin).squaredNorm() > r2) {
      it = voxels_.erase(it);
    } else {
      ++it;
    }
  }
}

VoxelMap::Neighbour VoxelMap::nearest(const Eigen::Vector3d& q, double max_distance) const {
  Neighbour best;
  double best_d2 = max_distance * max_distance;
  const Eigen::Vector3i c = key(q);
  // Only the 27 voxels around q are searched (as KISS-ICP): a gate wider than one voxel is
  // effectively cut to between one and two voxels, which keeps the query O(27 * N).
  constexpr int reach = 1;
  // Search order is fixed (the centre voxel first, then x, y, z loops; points in stored order)
  // and only strictly closer points replace the best, so the result never depends on hash-map
  // iteration order. A neighbour voxel whose box lies farther than the best so far (or the
  // gate) is skipped: with a gate below a voxel most of the 26 neighbours are, which makes the
  // query several times cheaper than KISS-ICP's full 27-voxel scan.
  const auto scan_voxel = [&](const Eigen::Vector3i& v) {
    const auto it = voxels_.find(v);
    if (it == voxels_.end()) return;
    for (const MapPoint& mp : it->second) {
      const double d2 = (mp.position - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best.point = &mp;
      }
    }
  };
  scan_voxel(c);
  const Eigen::Vector3d local = q / voxel_size_ - c.cast<double>();  // in [0, 1)^3
  for (int dx = -reach; dx <= reach; ++dx) {
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dz = -reach; dz <= reach; ++dz) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        // Squared distance from q to the neighbour voxel's box, in voxel units.
        const auto gap = [](int d, double u) { return d < 0 ? u : (d > 0 ? 1.0 - u : 0.0); };
        const double gx = gap(dx, local.x()), gy = gap(dy, local.y()), gz = gap(dz, local.z());
        const double box_d2 = (gx * gx + gy * gy + gz * gz) * voxel_size_ * voxel_size_;
        if (box_d2 >= best_d2) continue;
        scan_voxel(Eigen::Vector3i(c.x() + dx, c.y() + dy, c.z() + dz));
      }
    }
  }
  best.squared_distance = best.point != nullptr ? best_d2 : std::numeric_limits<double>::infinity();
  return best;
}

std::size_t VoxelMap::size() const {
  std::size_t n = 0;
  for (const auto& [k, v] : voxels_) n += v.size();
  return n;
}

void VoxelMap::within(const Eigen::Vector3d& q, double radius, std::vector<const MapPoint*>& out) const {
  const double r2 = radius * radius;
  const Eigen::Vector3i c = key(q);
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = voxels_.find(Eigen::Vector3i(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it == voxels_.end()) continue;
        for (const MapPoint& mp : it->second)
          if ((mp.position - q).squaredNorm() <= r2) out.push_back(&mp);
      }
    }
  }
}

}  // namespace debias::odometry
