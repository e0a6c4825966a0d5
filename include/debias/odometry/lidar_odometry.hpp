#pragma once
// Frame-to-map lidar odometry on keypoints (paper, "Point Matching" and "Trajectory
// Estimation"): each frame is registered against a voxel-hash local map of earlier registered
// keypoints, with the Geman-McClure point-to-plane / point-to-point cost and a STEAM constant-
// velocity prior over a two-state sliding window (registration.hpp), then added to the map.
//
// Per frame:
//   1. predict x_k = (exp(dt varpi_{k-1}^) T_{k-1}, varpi_{k-1}) (constant velocity);
//   2. gate = 3 sigma, Geman-McClure c = sigma / 3 (KISS-ICP's adaptive threshold: sigma is the
//      RMS of past deviations of the registered pose from the prediction);
//   3. register (re-matching each iteration) and marginalize x_{k-1}: the Schur complement of the
//      window information becomes the Gaussian prior on x_k for the next frame;
//   4. add the keypoints to the map (world frame, normals rotated), drop voxels beyond max_range.
// Robustness: the first frame's velocity has a weak prior (initial_velocity_sigma), so frame 1's
// registration sets it; the first frames iterate longer; in continuous time frame 0 is put into
// the map again, de-skewed with the velocity frame 1 estimated, and frame 1 re-registered. A frame with too few matches
// or a non-finite solve takes the motion-prior prediction (FrameResult::fallback, counted and logged). A pose is never
// NaN.
#include <cstddef>
#include <deque>

#include "debias/cloud/keypoint.hpp"
#include "debias/odometry/config.hpp"
#include "debias/odometry/laser_calibration.hpp"
#include "debias/odometry/registration.hpp"
#include "debias/odometry/voxel_map.hpp"

namespace debias::odometry {

/// KISS-ICP's adaptive threshold: sigma is the RMS of past deviations of the registered pose from
/// the prediction (as a displacement at max_range); the initial threshold until a frame deviated
/// by more than min_motion.
class AdaptiveThreshold {
 public:
  AdaptiveThreshold(double initial, double min_motion, double max_range)
      : initial_(initial), min_motion_(min_motion), max_range_(max_range) {}
  [[nodiscard]] double sigma() const;
  void update(const Mat4& predicted, const Mat4& registered);

 private:
  double initial_, min_motion_, max_range_;
  double sse_ = 0.0;
  std::size_t samples_ = 0;
};

class LidarOdometry {
 public:
  /// Validates the configuration (throws InputError).
  explicit LidarOdometry(const OdometryConfig& config);

  /// Registers the next frame (frames in order). `timestamp` in seconds (e.g. times.txt);
  /// keypoint times, when present, are relative to it.
  FrameResult register_frame(const cloud::KeypointCloud& keypoints, double timestamp);

  [[nodiscard]] const OdometryConfig& config() const { return config_; }
  [[nodiscard]] const VoxelMap& map() const { return map_; }
  [[nodiscard]] const geometry::Trajectory& poses() const { return poses_; }
  [[nodiscard]] std::size_t frames() const { return poses_.size(); }
  [[nodiscard]] std::size_t fallbacks() const { return fallbacks_; }
  /// The adaptive threshold sigma (metres) that the next frame will use.
  [[nodiscard]] double sigma() const;
  /// The per-laser errors learned so far (OdometryConfig::laser_calibration; empty when off).
  [[nodiscard]] const std::vector<LaserError>& laser_errors() const { return calibration_.errors(); }
  [[nodiscard]] const LaserCalibration& laser_calibration() const { return calibration_; }
  /// Corrects every later frame's keypoints with these per-laser errors (learned elsewhere).
  void set_laser_errors(const std::vector<LaserError>& errors) { calibration_.set_errors(errors); }

  /// How observe_at_pose matches a frame at its known pose.
  struct AtPose {
    double gate = 0.5;       ///< [m] match distance (the Geman-McClure scale is gate / 3)
    double min_range = 0.0;  ///< [m] nearer keypoints teach no laser
    /// [m] > 0: each keypoint is compared with the plane fitted to the map's points within this
    /// radius of its match (earlier frames, other rings, other ranges) instead of its own
    /// normal, which its scan computes across neighbouring rings whose lifts are the errors to
    /// be learned; a match without a planar neighbourhood teaches nothing. 0: its own normal.
    double plane_radius = 0.0;
  };
  /// Instead of registering: places the frame at a known pose T_w_s (ground truth), adds its
  /// planar keypoints' residuals against the map to the per-laser equations, and maps it. A
  /// drive observed this way teaches the sensor's calibration without the pose absorbing any of it.
  void observe_at_pose(const cloud::KeypointCloud& keypoints, const Mat4& T_w_s, const AtPose& how);

 private:
  std::vector<Sample> prepare(const cloud::KeypointCloud& keypoints) const;
  void update_map(const std::vector<Sample>& samples, const State& x, bool continuous);
  /// Adds the registered frame's residuals to the self-calibration and re-solves it.
  void learn_calibration(const std::vector<Sample>& samples, const RegistrationResult& reg,
                         const RegistrationOptions& opt, const FrameResult& out);
  /// Frame 1 registered from each of OdometryConfig::initial_speeds; the best result, with
  /// window.current set to the guess it came from.
  RegistrationResult register_from_speeds(const std::vector<Sample>& samples, Window& window,
                                          const RegistrationOptions& opt, const OdometryConfig& config);
  /// The basin retry of OdometryConfig::basin_retry_ratio, when `reg` fits far worse than the
  /// recent frames; sets out.retried / out.suspect.
  /// Without velocity_from_scan: a frame whose cost per match exceeds velocity_step_cost_ratio x
  /// the recent median is solved again with the scan informing its velocity; sets
  /// out.velocity_resolved.
  void resolve_velocity_step(const std::vector<Sample>& samples, const Window& window, const RegistrationOptions& opt,
                             const OdometryConfig& config, RegistrationResult& reg, FrameResult& out);
  void retry_from_wide_basin(const std::vector<Sample>& samples, const Window& predicted,
                             const RegistrationOptions& opt, const OdometryConfig& config, std::size_t k,
                             RegistrationResult& reg, FrameResult& out);
  /// Frame 0 defines the world (T_w_s = I, velocity unknown) and fills the map.
  void bootstrap_first_frame(const std::vector<Sample>& samples, double timestamp, bool continuous, FrameResult& out);
  /// The time since the previous frame; 0.1 s (and a warning) when the stamps do not increase.
  double frame_interval(double timestamp, std::size_t k, FrameResult& out) const;
  /// The window over x_{k-1} and the constant-velocity prediction of x_k.
  [[nodiscard]] Window predict(double dt) const;
  /// Gate and Geman-McClure scale from the adaptive threshold; longer iterations for frames 1, 2.
  [[nodiscard]] RegistrationOptions frame_options(std::size_t k, bool continuous) const;
  /// The configuration for this frame: point-to-point terms too when it has too few planes.
  OdometryConfig config_for_frame(const std::vector<Sample>& samples, std::size_t k, FrameResult& out) const;
  /// Frame 1: from the initial speeds, then against frame 0 re-deskewed by varpi_0, then refined.
  RegistrationResult register_second_frame(const std::vector<Sample>& samples, Window& window,
                                           const RegistrationOptions& opt, const OdometryConfig& config,
                                           bool continuous);
  /// The state a frame ends with: the registration's, or the prediction when it failed; never NaN.
  State accept(const RegistrationResult& reg, const Window& window, const Mat4& predicted, std::size_t samples,
               std::size_t k, FrameResult& out);
  /// The fit's statistics in `out`, the recent fits the retries compare with, the degeneracy.
  void score_fit(const RegistrationResult& reg, std::size_t samples, std::size_t k, FrameResult& out);

  OdometryConfig config_;
  VoxelMap map_;
  geometry::Trajectory poses_;
  State last_;                        // x_{k-1}
  Mat12 last_W_ = Mat12::Identity();  // whitening of its marginal
  double last_time_ = 0.0;
  std::vector<Sample> first_samples_;  // frame 0, re-deskewed once varpi_0 is known
  std::size_t fallbacks_ = 0;
  AdaptiveThreshold threshold_;
  LaserCalibration calibration_;
  std::deque<double> recent_inlier_fractions_;  // of the last basin_retry_window registered frames
  std::deque<double> recent_costs_per_match_;   // likewise, their final cost over their matches
};

}  // namespace debias::odometry
