#pragma once
#include <cstddef>
#include <vector>

namespace debias::io {

/// One lidar return as KITTI stores it: sensor frame (x forward, y left, z up), metres;
/// reflectance in [0, 1].
struct PointXYZI {
  float x, y, z, reflectance;
};

/// One sweep of the lidar.
struct Scan {
  std::vector<PointXYZI> points;
  /// Per-point time in seconds relative to the frame's time stamp (empty when the data has
  /// none, as in the KITTI odometry release which is motion-compensated).
  std::vector<float> times;
  /// Points dropped on reading because a coordinate was NaN or Inf.
  std::size_t dropped_nonfinite = 0;

  [[nodiscard]] bool has_times() const { return !times.empty(); }
  [[nodiscard]] std::size_t size() const { return points.size(); }
};

}  // namespace debias::io
