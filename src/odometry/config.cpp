#include "debias/odometry/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "debias/base/error.hpp"

namespace debias::odometry {
namespace {

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok) {
    throw InputError(fmt::format("odometry config: {} = {} must be {}", field, value, rule));
  }
}

}  // namespace

void OdometryConfig::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require(positive(voxel_size), "voxel_size", voxel_size, "> 0");
  require(max_points_per_voxel >= 1, "max_points_per_voxel", max_points_per_voxel, ">= 1");
  require(std::isfinite(min_point_distance) && min_point_distance >= 0.0, "min_point_distance", min_point_distance,
          ">= 0");
  require(positive(max_range), "max_range", max_range, "> 0");
  require(std::isfinite(min_range) && min_range >= 0.0 && min_range < max_range, "min_range", min_range,
          "in [0, max_range)");
  require(positive(initial_threshold), "initial_threshold", initial_threshold, "> 0");
  require(std::isfinite(min_motion) && min_motion >= 0.0, "min_motion", min_motion, ">= 0");
  require(positive(gate_sigmas), "gate_sigmas", gate_sigmas, "> 0");
  require(std::isfinite(fixed_gate), "fixed_gate", fixed_gate, "finite");
  require(positive(plane_sigma), "plane_sigma", plane_sigma, "> 0");
  require(positive(point_sigma), "point_sigma", point_sigma, "> 0");
  require(std::isfinite(gm_scale), "gm_scale", gm_scale, "finite (<= 0 for adaptive)");
  require(positive(qc_translation), "qc_translation", qc_translation, "> 0");
  require(positive(qc_rotation), "qc_rotation", qc_rotation, "> 0");
  require(positive(initial_velocity_sigma), "initial_velocity_sigma", initial_velocity_sigma, "> 0");
  require(max_iterations >= 1, "max_iterations", max_iterations, ">= 1");
  require(first_frame_iterations >= 1, "first_frame_iterations", first_frame_iterations, ">= 1");
  require(std::isfinite(first_frame_refine) && first_frame_refine >= 0.0 && first_frame_refine <= 1.0,
          "first_frame_refine", first_frame_refine, "in [0, 1]");
  require(positive(convergence_translation), "convergence_translation", convergence_translation, "> 0");
  require(positive(convergence_rotation), "convergence_rotation", convergence_rotation, "> 0");
  require(std::isfinite(rematch_translation) && rematch_translation >= 0.0, "rematch_translation", rematch_translation,
          ">= 0");
  require(std::isfinite(rematch_rotation) && rematch_rotation >= 0.0, "rematch_rotation", rematch_rotation, ">= 0");
  for (const double v : initial_speeds) {
    require(std::isfinite(v), "initial_speeds", v, "finite");
  }
  require(ceres_inner_iterations >= 1, "ceres_inner_iterations", ceres_inner_iterations, ">= 1");
  require(std::isfinite(degeneracy_ratio) && degeneracy_ratio >= 0.0, "degeneracy_ratio", degeneracy_ratio, ">= 0");
  require(block_size >= 1, "block_size", static_cast<double>(block_size), ">= 1");
  require(std::isfinite(velocity_step_cost_ratio) && velocity_step_cost_ratio >= 0.0, "velocity_step_cost_ratio",
          velocity_step_cost_ratio, ">= 0");
  require(std::isfinite(basin_retry_ratio) && basin_retry_ratio >= 0.0 && basin_retry_ratio <= 1.0, "basin_retry_ratio",
          basin_retry_ratio, "in [0, 1]");
  require(positive(laser_calibration_noise), "laser_calibration_noise", laser_calibration_noise, "> 0");
  require(positive(laser_calibration_elevation_sigma), "laser_calibration_elevation_sigma",
          laser_calibration_elevation_sigma, "> 0");
  require(positive(laser_calibration_range_sigma), "laser_calibration_range_sigma", laser_calibration_range_sigma,
          "> 0");
  require(basin_retry_window >= 1, "basin_retry_window", static_cast<double>(basin_retry_window), ">= 1");
}

std::string OdometryConfig::fingerprint() const {
  std::ostringstream out;
  out.precision(17);  // round-trip: equal configs give equal text, different ones differ
  const double fields[] = {voxel_size,
                           static_cast<double>(max_points_per_voxel),
                           min_point_distance,
                           max_range,
                           min_range,
                           initial_threshold,
                           min_motion,
                           gate_sigmas,
                           fixed_gate,
                           static_cast<double>(normal_source),
                           plane_sigma,
                           point_sigma,
                           gm_scale,
                           static_cast<double>(use_nonplanar),
                           static_cast<double>(min_planar_keypoints),
                           qc_translation,
                           qc_rotation,
                           initial_velocity_sigma,
                           static_cast<double>(use_motion_prior),
                           static_cast<double>(continuous_time),
                           static_cast<double>(velocity_from_scan),
                           velocity_step_cost_ratio,
                           static_cast<double>(solver),
                           static_cast<double>(max_iterations),
                           static_cast<double>(first_frame_iterations),
                           first_frame_refine,
                           convergence_translation,
                           convergence_rotation,
                           rematch_translation,
                           rematch_rotation,
                           static_cast<double>(ceres_inner_iterations),
                           static_cast<double>(min_matches),
                           degeneracy_eigenvalue,
                           degeneracy_ratio,
                           static_cast<double>(block_size),
                           basin_retry_ratio,
                           static_cast<double>(basin_retry_window),
                           static_cast<double>(laser_calibration),
                           static_cast<double>(laser_calibration_start),
                           laser_calibration_noise,
                           laser_calibration_elevation_sigma,
                           laser_calibration_range_sigma,
                           static_cast<double>(laser_calibration_centered),
                           laser_calibration_min_range};
  for (const double f : fields) out << f << ' ';
  out << "speeds";
  for (const double v : initial_speeds) out << ' ' << v;
  return out.str();
}

}  // namespace debias::odometry
