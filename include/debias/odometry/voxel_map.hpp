#pragma once
// Local map of registered keypoints in the world frame: a voxel hash (as KISS-ICP's
// VoxelHashMap) holding at most N points per voxel, each with its plane normal. Nearest
// neighbours by Euclidean distance over the 27 voxels around the query.
#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace debias::odometry {

struct MapPoint {
  Eigen::Vector3d position;  ///< metres, world frame
  Eigen::Vector3d normal;    ///< unit, world frame (the keypoint's normal rotated into the world)
  bool planar = false;
};

class VoxelMap {
 public:
  VoxelMap(double voxel_size, int max_points_per_voxel, double min_point_distance);

  /// Adds points (world frame). A point is skipped when its voxel is full or already holds a
  /// point closer than min_point_distance, so the map stays bounded and evenly spread.
  void add(const std::vector<MapPoint>& points);
  /// Drops every voxel whose first point is farther than max_range from origin.
  void remove_far(const Eigen::Vector3d& origin, double max_range);

  struct Neighbour {
    const MapPoint* point = nullptr;  ///< nullptr when nothing lies within max_distance
    double squared_distance = 0.0;
  };
  /// Nearest map point to q within max_distance, searched in the 27 voxels around q (so a gate
  /// wider than one voxel is effectively narrowed, as in KISS-ICP). Ties go to the first stored
  /// point, so the answer is deterministic.
  [[nodiscard]] Neighbour nearest(const Eigen::Vector3d& q, double max_distance) const;
  /// Every map point within `radius` of q (at most one voxel: the 27 voxels around q are
  /// searched), appended to `out` in a fixed order (voxels by offset, points as stored).
  void within(const Eigen::Vector3d& q, double radius, std::vector<const MapPoint*>& out) const;

  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] bool empty() const { return voxels_.empty(); }
  void clear() { voxels_.clear(); }

 private:
  struct VoxelHash {
    std::size_t operator()(const Eigen::Vector3i& v) const {
      // The spatial hash of Teschner et al. (2003), as KISS-ICP uses.
      return static_cast<std::size_t>(static_cast<std::uint32_t>(v.x()) * 73856093U ^
                                      static_cast<std::uint32_t>(v.y()) * 19349669U ^
                                      static_cast<std::uint32_t>(v.z()) * 83492791U);
    }
  };
  [[nodiscard]] Eigen::Vector3i key(const Eigen::Vector3d& p) const;

  double voxel_size_;
  int max_points_;
  double min_distance2_;
  std::unordered_map<Eigen::Vector3i, std::vector<MapPoint>, VoxelHash> voxels_;
};

}  // namespace debias::odometry
