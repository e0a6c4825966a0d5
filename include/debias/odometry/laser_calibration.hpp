#pragma once
// Online self-calibration of a multi-beam lidar's per-laser errors, learned from the odometry's
// own point-to-plane residuals (beyond the paper).
//
// A laser whose beam leaves at elevation theta_l + dtheta_l but is reported along theta_l, with a
// range offset dr_l, puts a point of range rho at p = (rho_true + dr_l) d(theta_l) instead of
// rho_true d(theta_l + dtheta_l). The measured point is corrected to first order as
//   p' = p + rho dtheta_l e_theta - dr_l e_r,
// e_r = p / rho the ray, e_theta the direction p moves when its elevation grows. On the ground
// such an error lifts a ring by about rho dtheta_l: a cone instead of a plane, which the odometry
// reads as pitch and z drift per metre driven (the calibration error moves the simulated HDL-64E's
// odometry most, results/odometry/bias-sources.md). Walls see dr_l (along the ray) but not dtheta_l
// (within the plane), the ground sees both, so the two are separable over a drive.
//
// After each registered frame, every matched planar keypoint of a known laser adds its residual
// r = n . (q - T(t)^-1 p') to that laser's 2x2 normal equations in x_l = (dtheta_l, dr_l),
// written for the uncorrected point so frames corrected with different estimates add up:
//   r0 = r + a^T x_l(current),  a = [rho n_s . e_theta, -n_s . e_r],  A_l += w a a^T, b_l += w a r0,
// n_s the plane normal in the sensor frame and w the Geman-McClure weight. The estimate
// x_l = (A_l / sigma^2 + P)^-1 b_l / sigma^2, with a Gaussian prior P toward zero, corrects the
// points of later frames. The odometry's pose absorbs what all lasers share; what the estimate
// learns is how the lasers disagree with one another, the part that bends the scan.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "debias/odometry/config.hpp"
#include "debias/odometry/cost_terms.hpp"

namespace debias::odometry {

struct Sample;
struct Correspondence;

/// One laser's estimated error.
struct LaserError {
  double elevation = 0.0;  ///< dtheta_l [rad]: the beam leaves this much above where it is reported
  double range = 0.0;      ///< dr_l [m]: added to every range it reports
};

class LaserCalibration {
 public:
  explicit LaserCalibration(const OdometryConfig& config);

  /// The point corrected by its laser's current estimate (unchanged for an unknown laser).
  [[nodiscard]] Vec3 corrected(const Vec3& p, std::uint16_t laser) const;

  /// Adds one registered frame's matches: `matches[i].sample` indexes `samples`. `T_world_point`
  /// gives, per match, the rotation taking its point into the world; residuals are weighted by
  /// the Geman-McClure scale the frame was solved with.
  void add_frame(const std::vector<Sample>& samples, const std::vector<Correspondence>& matches, const Mat4& T,
                 const Vec6& varpi, bool continuous, double gm_scale, double min_range = 0.0);

  /// Solves every laser's estimate from what was added (the frames from then on are corrected).
  void update();

  [[nodiscard]] const std::vector<LaserError>& errors() const { return errors_; }
  [[nodiscard]] std::size_t frames() const { return frames_; }

  /// One laser's normal equations, written for the uncorrected points (so they add over drives).
  struct Equations {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
  };
  [[nodiscard]] const std::vector<Equations>& equations() const { return equations_; }
  /// Adds another drive's equations (the same sensor): update() then solves from both.
  void add_equations(const std::vector<Equations>& other);
  /// The estimate the points are corrected with from now on (e.g. learned on other drives).
  void set_errors(const std::vector<LaserError>& errors);

 private:
  void remove_shared_elevation();

  OdometryConfig config_;
  std::vector<Equations> equations_;  // per laser
  std::vector<LaserError> errors_;    // per laser, the estimate the points are corrected with
  std::size_t frames_ = 0;
};

}  // namespace debias::odometry
