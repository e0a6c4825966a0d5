#pragma once
// An OctoMap occupancy octree (Hornung et al. 2013) built from lidar scans along a trajectory.
//
// Each scan is inserted as OctoMap's insertPointCloud does with discretize = true: the returns are
// moved into the world with T_w_s(k), reduced to one end point per voxel, and a ray is cast from
// the sensor origin t_w_s(k) to each end voxel. Voxels passed by a ray get a miss, end voxels a
// hit (a voxel that is both in one scan counts as a hit only), in log-odds:
//   L(n | z_1:k) = clamp(L(n | z_1:k-1) + L(n | z_k), l_min, l_max),
//   L(hit) = logit(prob_hit), L(miss) = logit(prob_miss)           (Hornung et al., eq. 2-3)
// A return farther than max_range carves free space up to max_range only and marks nothing
// occupied (OctoMap's maxrange). The tree prunes eight equal children into their parent on every
// update, so large free regions cost one node: memory grows with the surface seen, not with the
// volume swept.
//
// Beyond OctoMap's own insertPointCloud: the rays of a scan are traced in parallel (TBB, fixed
// blocks; the voxel sets are unions, so the map does not depend on the thread count), and the
// map counts, for every voxel, how many frames hit it (multi_view_fraction()).
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::map {

struct MapConfig {
  double resolution = 0.2;  ///< leaf edge length [m]
  double max_range = 40.0;  ///< rays are cut here; farther returns only carve free space [m]
  double min_range = 0.0;   ///< returns nearer than this are dropped (e.g. the car itself) [m]
  double prob_hit = 0.7;    ///< OctoMap's defaults
  double prob_miss = 0.4;
  double clamp_min = 0.1192;
  double clamp_max = 0.971;
  /// Largest "voxel seen in this scan" bitmap (one bit per voxel of the cube within max_range of
  /// the sensor) used to dedupe the ray voxels; beyond it (fine resolution and long range) a hash
  /// set is used, which gives the same map more slowly. 0 forces the hash set.
  double max_bitmap_bytes = 96e6;
  /// Throws InputError naming the field when a value is out of range.
  void validate() const;
};

/// One occupied leaf: centre in the world frame and edge length (a pruned leaf is larger than
/// the resolution).
struct Voxel {
  Eigen::Vector3f centre;
  float size;
};

/// Figures of a map after insertion.
struct MapStats {
  std::size_t frames = 0;            ///< scans inserted
  std::size_t points = 0;            ///< returns within range, summed over scans
  std::size_t occupied_voxels = 0;   ///< occupied volume in leaves of edge `resolution`
  std::size_t leaves = 0;            ///< leaf nodes (occupied and free) of the pruned tree
  std::size_t memory_bytes = 0;      ///< octomap::OcTree::memoryUsage()
  double multi_view_fraction = 0.0;  ///< occupied voxels hit from more than one frame / occupied voxels hit
};

class OccupancyMap {
 public:
  explicit OccupancyMap(const MapConfig& config);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  /// Inserts one scan: `points` in the sensor frame, seen from pose T_w_s (sensor origin =
  /// translation of T_w_s). Non-finite points are ignored.
  void insert(const std::vector<Eigen::Vector3f>& points, const geometry::Mat4& T_w_s);

  [[nodiscard]] MapStats stats() const;
  [[nodiscard]] const MapConfig& config() const;
  /// Every occupied leaf (pruned leaves once, with their larger size).
  [[nodiscard]] std::vector<Voxel> occupied() const;

  /// Writes the map as an OctoMap binary tree (.bt, readable by octovis and any OctoMap user).
  /// As octomap::OcTree::writeBinary does, the map is first turned into its maximum-likelihood
  /// estimate (every leaf occupied or free) and pruned, so insert nothing afterwards.
  /// Throws InputError when the file cannot be written.
  void write_bt(const std::filesystem::path& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The occupied leaves of a .bt file (InputError when it cannot be read), with its resolution.
std::vector<Voxel> read_bt_occupied(const std::filesystem::path& path, double* resolution = nullptr);
/// Occupied volume of a .bt file in leaves of its resolution (what MapStats::occupied_voxels counts).
std::size_t count_bt_occupied_voxels(const std::filesystem::path& path);

}  // namespace debias::map
