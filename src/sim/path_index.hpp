#pragma once
// Nearest-point queries against the trajectory's ground track (xy), for laying out the world.
// The track is resampled every `spacing` metres and bucketed in a hash grid; a query projects
// onto the two segments around each nearby sample and searches outward ring by ring.
#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::sim {

class PathIndex {
 public:
  explicit PathIndex(const geometry::Trajectory& T_w_s, double spacing = 1.0, double cell = 16.0);

  struct Nearest {
    bool found = false;
    double dist = 0.0;        ///< horizontal distance to the track [m]
    Eigen::Vector2d foot;     ///< closest track point (xy)
    double z = 0.0;           ///< track (sensor) height at the foot
    Eigen::Vector2d tangent;  ///< unit direction of travel at the foot
    Eigen::Vector2d normal;   ///< unit vector from the foot towards the query (tangent-left if on it)
  };
  /// Closest point of the track within `max_dist` (found = false if none).
  [[nodiscard]] Nearest nearest(const Eigen::Vector2d& q, double max_dist) const;

  /// Resampled track points (x, y, z), in order of travel.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& samples() const { return samples_; }

 private:
  [[nodiscard]] std::int64_t cell_of(double v) const;
  [[nodiscard]] static std::uint64_t key(std::int64_t ix, std::int64_t iy);
  std::vector<Eigen::Vector3d> samples_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

}  // namespace debias::sim
