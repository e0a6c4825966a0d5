#pragma once
// Maps of one sequence along several trajectories at once: every scan is read once and inserted
// into each trajectory's octree (occupancy_map.hpp), and a subsample of it is kept, in the world,
// for the mean map entropy (entropy.hpp). Only a batch of scans is in memory at a time.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"
#include "debias/map/entropy.hpp"
#include "debias/map/occupancy_map.hpp"

namespace debias::map {

struct BuildConfig {
  MapConfig map;
  std::size_t every_kth_frame = 1;  ///< frames 0, k, 2k, ... are mapped
  /// Points kept for the entropy over the whole sequence: each scan keeps every s-th return with
  /// s = ceil(points of the first scan x frames mapped / budget) (the same s for every trajectory).
  std::size_t cloud_budget = 3'000'000;
  std::size_t batch = 8;  ///< scans read concurrently
  EntropyConfig entropy;
};

/// Returns the points of frame k in the sensor frame; called concurrently from several threads.
using FrameLoader = std::function<std::vector<Eigen::Vector3f>(std::size_t frame)>;

struct NamedTrajectory {
  std::string name;            ///< "odometry", "corrected", "gt", ...
  geometry::Trajectory T_w_s;  ///< one pose a frame (sensor -> world)
};

/// Everything the report says about one map.
struct MapQuality {
  std::string name;
  MapStats stats;
  EntropyResult entropy;
  std::size_t cloud_points = 0;  ///< size of the aggregated cloud the entropy was computed on
  std::size_t cloud_stride = 1;
  double insert_seconds = 0.0;  ///< wall time of the insertions (all trajectories together)
  double entropy_seconds = 0.0;
};

struct BuiltMap {
  OccupancyMap map;
  std::vector<Eigen::Vector3f> cloud;  ///< aggregated world-frame subsample
  MapQuality quality;                  ///< stats and entropy filled by evaluate()
};

/// Builds one map per trajectory over `frames` frames. Throws std::invalid_argument when a
/// trajectory has fewer poses than frames. `progress(done, total)` is called after each batch.
std::vector<BuiltMap> build_maps(const BuildConfig& config, std::size_t frames, const FrameLoader& load,
                                 const std::vector<NamedTrajectory>& trajectories,
                                 const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Fills built.quality (map figures, mean map entropy of the cloud).
void evaluate(BuiltMap& built, const EntropyConfig& entropy);

}  // namespace debias::map
