#pragma once
// One frame's registration: re-match against the local map, minimize the cost of cost_terms.hpp
// over a two-state sliding window, repeat until converged (paper, "Point Matching" and
// "Trajectory Estimation"; the window and marginal prior follow STEAM-ICP's shape).
//
// Window: x_{k-1} = (T_{k-1}, varpi_{k-1}) with a Gaussian (marginal) prior from its own solve,
// x_k = (T_k, varpi_k) free; the motion prior links them; the measurements of frame k depend on
// x_k only (T(t) = exp(t varpi_k^) T_k). Total cost
//   F = sum_j rho(u_j^2) + 0.5 |r_motion|^2 + 0.5 |r_marginal|^2.
// Two solvers minimize the same F:
//   - Gauss-Newton (IRLS): one weighted normal-equation step per re-match, weights 2 rho'(u^2);
//     hand-written because the system is 24x24 and building it is one pass over the matches,
//     about 10x faster than building a Ceres problem of thousands of residual blocks per frame.
//   - Ceres: Levenberg-Marquardt on the same residuals with GemanMcClureLoss, per re-match.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "debias/odometry/config.hpp"
#include "debias/odometry/cost_terms.hpp"
#include "debias/odometry/voxel_map.hpp"

namespace debias::odometry {

using Mat24 = Eigen::Matrix<double, 24, 24>;
using Vec24 = Eigen::Matrix<double, 24, 1>;

/// A frame state in STEAM convention: T = T_{k,0} (world -> sensor), w = body velocity.
struct State {
  Mat4 T = Mat4::Identity();
  Vec6 w = Vec6::Zero();
};

/// A keypoint prepared for registration (sensor frame, doubles).
struct Sample {
  Vec3 p = Vec3::Zero();
  Vec3 n = Vec3::UnitZ();  ///< the keypoint's unit normal, sensor frame
  double t = 0.0;          ///< seconds relative to the frame stamp
  bool planar = false;
  std::uint16_t laser = 0xFFFF;  ///< cloud::Keypoint::laser
};

/// A matched pair: keypoint p (sensor frame, time t) and map point q (world), with the normal
/// (world) used if the term is point-to-plane.
struct Correspondence {
  Vec3 p, q, n;
  double t = 0.0;
  bool planar = false;
  double sigma_scale = 1.0;  ///< the point-to-plane sigma's factor (OdometryConfig::elevation_weight_range)
  std::size_t sample = 0;    ///< index of the matched Sample
};

/// The sliding window of two states.
struct Window {
  State previous;                        ///< x_{k-1}: initial value and mean of its marginal prior
  Mat12 previous_W = Mat12::Identity();  ///< whitening of that marginal prior (W^T W = information)
  State current;                         ///< x_k: initial guess (the constant-velocity prediction)
  double dt = 0.1;                       ///< seconds between the two frame stamps
};

struct RegistrationOptions {
  double gate = 1.0;        ///< metres, max correspondence distance
  double gm_scale = 1.0;    ///< Geman-McClure c, whitened units
  bool continuous = false;  ///< per-point poses T(t) (needs sample times)
  int max_iterations = 30;
};

struct RegistrationResult {
  State previous, current;
  int iterations = 0;
  std::size_t matches = 0;
  std::size_t inliers = 0;               ///< matches with u^2 < c^2
  double cost = 0.0;                     ///< F at the solution
  Mat6 pose_information = Mat6::Zero();  ///< measurement-only information of eps_k (IRLS weights)
  Mat24 information = Mat24::Zero();     ///< full window information at the solution
  bool converged = false;
  bool ok = false;  ///< false: too few matches or a non-finite step
  /// With OdometryConfig::laser_calibration: the matches at the solution and the state their
  /// points were placed with (the velocity the scan was deskewed by), for the self-calibration.
  std::vector<Correspondence> solution_matches;
  State measured;
};

/// Nearest-neighbour matches of the samples under state x (parallel over fixed blocks; output
/// order is the sample order, independent of the thread count).
std::vector<Correspondence> match(const std::vector<Sample>& samples, const VoxelMap& map, const State& x, double gate,
                                  bool continuous, const OdometryConfig& config);

/// The planar matches with each plane replaced by the one fitted to the map's points within
/// `radius` of its map point (their centroid and least-variance axis); a match whose
/// neighbourhood is too sparse or not flat is dropped. For matching at known poses
/// (LidarOdometry::observe_at_pose): a plane seen over many frames and rings.
std::vector<Correspondence> with_map_planes(std::vector<Correspondence> matches, const VoxelMap& map, double radius);

/// The measurement part of the normal equations at x_k: H = sum w J^T J, g = sum w J^T r over
/// [eps_k, delta_k] (12), cost = sum rho(u^2). Deterministic block reduction.
struct NormalEquations {
  Mat12 H = Mat12::Zero();
  Vec12 g = Vec12::Zero();
  double cost = 0.0;
  std::size_t inliers = 0;
};
NormalEquations accumulate(const std::vector<Correspondence>& matches, const State& x, const GemanMcClure& loss,
                           bool continuous, const OdometryConfig& config);

/// Registers one frame. The solver is OdometryConfig::solver.
RegistrationResult register_frame_window(const std::vector<Sample>& samples, const VoxelMap& map, const Window& window,
                                         const RegistrationOptions& options, const OdometryConfig& config);

}  // namespace debias::odometry
