#pragma once
// Configuration and per-frame result of the lidar odometry (paper, "Point Matching" and
// "Trajectory Estimation"). Plain structs with defaults; validated once by validate().
#include <cstddef>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::odometry {

/// Which normal the point-to-plane term uses.
enum class NormalSource {
  kKeypoint,  ///< the keypoint's own plane normal, rotated into the world (the paper's choice)
  kMap,       ///< the normal stored with the matched map point (the keypoint's where that point has none)
};

/// Which solver minimizes the (identical) cost.
enum class SolverKind {
  kGaussNewton,  ///< hand-written IRLS Gauss-Newton on the 24-dim window; fast (default)
  kCeres,        ///< Ceres Levenberg-Marquardt with the custom Geman-McClure loss
};

struct OdometryConfig {
  // --- local map (voxel hash, as KISS-ICP) ---
  double voxel_size = 1.0;        ///< metres, edge of a map voxel
  int max_points_per_voxel = 20;  ///< points kept per voxel (first come; 10 is 1.3x faster, as accurate on KITTI, worse
                                  ///< on the synthetic drive)
  double min_point_distance = 0.1;  ///< metres; a new map point this close to one in its voxel is skipped
  double max_range = 100.0;         ///< metres; keypoints beyond are ignored, map voxels beyond are dropped
  double min_range = 1.0;           ///< metres; keypoints closer (the ego vehicle) are ignored

  // --- matching gate (KISS-ICP adaptive threshold) ---
  double initial_threshold = 2.0;  ///< metres, sigma before any motion has been observed
  double min_motion = 0.1;         ///< metres; frames whose model error is smaller don't update sigma
  double gate_sigmas = 3.0;        ///< max correspondence distance = gate_sigmas * sigma
  double fixed_gate = 0.0;         ///< metres; > 0 replaces the adaptive gate by a fixed one

  // --- cost terms (paper eq. point-to-plane / point-to-point, Geman-McClure) ---
  NormalSource normal_source = NormalSource::kKeypoint;
  double plane_sigma = 1.0;  ///< metres; u = |n^T e| / plane_sigma (1 = the paper literally)
  double point_sigma = 1.0;  ///< metres; R = point_sigma^2 I for point-to-point terms
  /// Beyond the paper: > 0 widens each point-to-plane term's sigma by sqrt(1 + (r n.e / this)^2)
  /// (metres), r the point's range and e the direction an error of its laser's elevation angle
  /// moves it. Such an error displaces a point by r delta along e: on the ground (n along e) a
  /// bias along the normal that grows with range, on a wall (n across e) a shift within the plane.
  /// 0 = every term alike, the paper.
  double elevation_weight_range = 0.0;
  /// Geman-McClure scale c in whitened units; <= 0 means adaptive: c = sigma / (3 * plane_sigma),
  /// with sigma the adaptive gate (KISS-ICP's kernel choice).
  double gm_scale = -1.0;
  /// Include point-to-point terms for the non-planar keypoints. Off by default: matched to the
  /// nearest map point, they pull a scan onto the ring pattern of the scans before it, so the
  /// estimate follows only part of a real attitude change (results/defaults.md).
  bool use_nonplanar = false;
  /// A frame with fewer planar keypoints than this uses the point-to-point terms as well (a
  /// scene without planes), with a warning, whatever use_nonplanar says.
  std::size_t min_planar_keypoints = 200;

  // --- motion prior (white-noise-on-acceleration, STEAM) ---
  /// Power spectral density Q_c = diag(qc_translation x3, qc_rotation x3), units (m/s^2)^2 s and
  /// (rad/s^2)^2 s, in the same whitened units as the measurements.
  double qc_translation = 1.0;
  double qc_rotation = 0.1;
  double initial_velocity_sigma = 100.0;  ///< prior sigma on the first frame's velocity (unknown)
  /// Forward speeds (m/s, along the sensor's x axis) tried as frame 1's initial velocity, for a
  /// sequence that starts at full speed (2.5 m a frame at 25 m/s lies beyond the 27-voxel
  /// search, so standing still converges 2.7 m off in the box-world test). Standing still is
  /// solved in full, the others for 10 iterations; a moving guess wins with a cost per match
  /// below 0.8 times standing still's (and at least half its matches), and is then solved in
  /// full. Empty (default) = standing only: on real starts from rest the guesses cost frame-1
  /// iterations and gain nothing (results/defaults.md).
  std::vector<double> initial_speeds;
  bool use_motion_prior = true;

  // --- continuous time ---
  /// When true and the keypoints carry times, each point's pose is T(t) = exp(t varpi^) T_k.
  bool continuous_time = true;
  /// Whether the scan's points inform the velocity (through their deskew) or only the motion
  /// prior does, the points being deskewed by the velocity predicted before the solve and held
  /// fixed (off, the default).
  /// Near standstill a raw scan hardly constrains the velocity (an omega_z twist is almost a yaw
  /// of the pose), so the sensor's biases push it away from the pose change and the next frames
  /// are deskewed wrongly (results/odometry/stops.md).
  bool velocity_from_scan = false;
  /// Without velocity_from_scan, a frame whose final cost per match exceeds this multiple of the
  /// median of the last basin_retry_window frames is solved again with its scan informing the
  /// velocity: the predicted deskew cannot follow a velocity step (a skid-steer turn on the spot
  /// stopping at once). 0 = never.
  double velocity_step_cost_ratio = 3.0;

  // --- per-laser self-calibration (laser_calibration.hpp) ---
  /// Learn each laser's elevation and range error from the residuals of the registered frames
  /// and correct the keypoints of the later ones (needs keypoints that know their laser; a no-op
  /// without). Off by default: on the simulated HDL-64E of seed 2026 (800 frames of the KITTI
  /// 07 / 05 paths, every bias on) 0.189 / 0.182 % -> 0.146 / 0.102 % (KISS-ICP 0.162 / 0.171 %),
  /// but over the correction's suite it doubles the drift of the highway (KITTI 01 path) in two
  /// configurations and the correction then makes one sequence 25 % worse
  /// (results/odometry/self-calibration.md, results/suite/laser-calibration.md).
  bool laser_calibration = false;
  std::size_t laser_calibration_start = 20;          ///< frames added before the first correction
  double laser_calibration_noise = 0.05;             ///< [m] sigma of one point-to-plane residual
  double laser_calibration_elevation_sigma = 0.005;  ///< [rad] prior sigma of a laser's elevation error
  double laser_calibration_range_sigma = 0.05;       ///< [m] prior sigma of a laser's range error
  /// Remove the information-weighted mean of the lasers' elevation errors from the estimate: what
  /// all lasers share tilts the ground like the pose does, so the online estimate of it follows
  /// the pose's own error instead of the sensor's (laser_calibration.hpp).
  bool laser_calibration_centered = false;
  /// [m] keypoints nearer than this teach the self-calibration nothing (0 = all): near the sensor
  /// the lowest rings' normals, computed across rings, are tilted by the lifts to be learned.
  double laser_calibration_min_range = 0.0;

  // --- solver ---
  SolverKind solver = SolverKind::kGaussNewton;
  int max_iterations = 30;          ///< outer iterations (each re-matches)
  int first_frame_iterations = 60;  ///< used while the velocity is still unknown (frames 1, 2)
  /// Frame 1 (no velocity known yet) is solved again from its first answer with the gate and the
  /// Geman-McClure scale times this factor; 0 = off. Off by default: it trades rotation for
  /// translation error on the KITTI snippets (results/defaults.md).
  double first_frame_refine = 0.0;
  double convergence_translation = 1e-3;  ///< metres; stop when the update is smaller ...
  double convergence_rotation = 1e-4;     ///< ... and the rotation update (rad) too (tighter costs time, not error)
  /// Gauss-Newton: after a step smaller than this (metres) and rematch_rotation (rad), the next
  /// iteration keeps the correspondences instead of re-matching (matching was ~2/3 of the
  /// odometry's time), and a converged solve reports cost and information on the last matches.
  /// 0 = re-match every iteration and once more at the solution. Nearly twice the frames/s at
  /// the same error (results/defaults.md).
  double rematch_translation = 0.01;
  double rematch_rotation = 1e-3;
  int ceres_inner_iterations = 5;  ///< LM iterations per outer iteration (Ceres solver)

  // --- robustness ---
  std::size_t min_matches = 50;         ///< fewer matches: fall back to the motion prior
  double degeneracy_eigenvalue = 1e-6;  ///< smallest information eigenvalue below this warns
  /// FrameResult::degeneracy below this warns and flags the frame degenerate. The absolute
  /// eigenvalue above never fires on real scenes (hundreds of matches sum to a large number in
  /// every direction, results/sim/degenerate.md); this is relative to the total.
  double degeneracy_ratio = 0.02;

  /// A frame whose inlier fraction falls below this fraction of the median of the last
  /// `basin_retry_window` frames is solved again from the same prediction with the initial wide
  /// gate and kernel (initial_threshold), then refined with the adaptive ones, and the fit with
  /// more inliers is kept. The constant-velocity prediction misses a turn on the spot or a start
  /// from standing, and the adaptive kernel, narrow after a stop, then treats every displaced
  /// wall as an outlier and keeps the ground's answer (no yaw). 0 = off.
  double basin_retry_ratio = 0.6;
  std::size_t basin_retry_window = 50;

  // --- parallelism ---
  std::size_t block_size = 512;  ///< points per TBB block (fixed; makes sums thread-count independent)

  /// Throws debias::InputError naming the bad field.
  void validate() const;
  /// Every field as text: a job's stage hash includes it, so a changed default reruns the stage.
  [[nodiscard]] std::string fingerprint() const;
};

/// What the odometry reports per frame (written to the store by the pipeline).
struct FrameResult {
  geometry::Mat4 T_w_s = geometry::Mat4::Identity();  ///< pose: maps sensor points into the world
  /// Body-centric velocity varpi (STEAM convention, dT_{k,0}/dt = varpi^ T_{k,0}), [nu; omega],
  /// m/s and rad/s. For forward motion nu_x is negative.
  geometry::Vec6 velocity = geometry::Vec6::Zero();
  int iterations = 0;
  std::size_t matches = 0;       ///< correspondences within the gate at the last iteration
  std::size_t keypoints = 0;     ///< keypoints offered (after range filtering)
  double inlier_fraction = 0.0;  ///< matches with u < gm scale, over keypoints
  double final_cost = 0.0;       ///< total cost (measurements + priors) at the solution
  double seconds = 0.0;          ///< wall time of register_frame
  double min_eigenvalue = 0.0;   ///< smallest eigenvalue of the 6x6 measurement information of the pose
  /// How well the weakest translation direction is constrained, relative to all: the smallest
  /// eigenvalue of the translation information with the rotation marginalised (Schur
  /// complement of the pose information), over the trace of the translation block. In [0, 1/3]:
  /// 1/3 when normals cover the three axes evenly, 0 along a tunnel.
  double degeneracy = 0.0;
  double gate = 0.0;        ///< metres, the correspondence distance used
  bool fallback = false;    ///< true when the pose came from the motion prior alone
  bool degenerate = false;  ///< min_eigenvalue below degeneracy_eigenvalue or degeneracy below degeneracy_ratio
  bool retried = false;     ///< solved again from the wide basin (OdometryConfig::basin_retry_ratio)
  /// solved again with the scan informing its velocity (OdometryConfig::velocity_step_cost_ratio)
  bool velocity_resolved = false;
  /// The fit stayed far worse than the recent frames' even after the retry: its motion is not to
  /// be trusted (warned).
  bool suspect = false;
  std::string warning;  ///< empty, or why this frame is suspect
};

}  // namespace debias::odometry
