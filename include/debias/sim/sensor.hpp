#pragma once
// Laser geometry of the simulated Velodyne and its per-laser calibration error.
//
// Beam of laser l at firing column c (sensor frame, x forward, y left, z up):
//   azimuth  phi_c   = pi - 2 pi c / N      (the head turns clockwise seen from above; column
//                                            N/2 looks forward, at the frame time stamp)
//   d(theta, phi)    = [cos theta cos phi, cos theta sin phi, sin theta]
// With calibration bias the beam actually leaves along d(theta_l + dtheta_l, phi_c + dphi_l)
// while the point is reported along the nominal d(theta_l, phi_c) at range r + dr_l.
#include <cstdint>
#include <vector>

#include "debias/sim/config.hpp"

namespace debias::sim {

struct LaserTable {
  std::vector<double> elevation_rad;  ///< nominal elevation per laser, highest first
  int azimuth_steps = 0;              ///< firings per revolution per laser
  [[nodiscard]] int lasers() const { return static_cast<int>(elevation_rad.size()); }
};

/// Nominal table of a model. HDL-64E as in KITTI: 32 upper lasers evenly from +2.0 to -8.33 deg
/// (1/3 deg), 32 lower lasers from -8.83 to -24.8 deg; HDL-32E +10.67..-30.67 deg (4/3 deg);
/// VLP-16 +15..-15 deg (2 deg).
LaserTable laser_table(const SensorConfig& sensor);

/// Per-laser calibration error (all zero when the bias is off).
struct LaserCalibration {
  std::vector<double> d_elevation_rad;
  std::vector<double> d_azimuth_rad;
  std::vector<double> d_range;  ///< [m]
};

/// Drawn once per sensor from the seed: d ~ N(0, sigma^2) per laser, independently.
LaserCalibration draw_calibration(int lasers, const CalibrationBias& bias, std::uint64_t seed);

}  // namespace debias::sim
