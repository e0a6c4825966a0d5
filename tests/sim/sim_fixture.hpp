#pragma once
// Shared helpers for the simulator tests: small hand-made worlds with known answers.
#include <memory>

#include "debias/sim/simulator.hpp"
#include "debias/sim/world.hpp"

namespace simtest {

inline constexpr double kHeight = 1.73;

/// An ideal sensor: no bias, no noise, no dropouts, nothing lost for low intensity.
inline debias::sim::SimConfig ideal() {
  debias::sim::SimConfig c;
  c.sensor.range_noise_sigma = 0.0;
  c.sensor.dropout_probability = 0.0;
  c.sensor.min_intensity = 0.0;
  c.sensor.azimuth_steps = 360;
  return c;
}

/// A flat ground plane z = -kHeight (sensor at the origin), large enough for every laser.
inline std::shared_ptr<const debias::sim::World> flat_ground(float albedo = 0.3f) {
  auto w = std::make_shared<debias::sim::World>();
  w->add_plane({0, 0, -kHeight}, {0, 0, 1}, 500.0, {albedo, false});
  w->commit();
  return w;
}

inline debias::sim::Simulator single_pose(const debias::sim::SimConfig& c,
                                          std::shared_ptr<const debias::sim::World> w) {
  return debias::sim::Simulator(c, {Eigen::Matrix4d::Identity()}, {0.0}, std::move(w));
}

inline double range_of(const debias::io::PointXYZI& p) {
  return std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
}

}  // namespace simtest
