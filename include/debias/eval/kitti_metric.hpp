#pragma once
// The KITTI odometry metric, exactly as the official devkit (devkit_odometry,
// cpp/evaluate_odometry.cpp) defines it, on camera-0 poses T_w_cam (KITTI poses/NN.txt form):
//
//   dist(0) = 0, dist(i) = dist(i-1) + |t_gt(i) - t_gt(i-1)|          (path length of the GT)
//   first frames a = 0, 10, 20, ...  (step_size 10), lengths L in {100, 200, ..., 800} m
//   b = the first frame with dist(b) > dist(a) + L (the segment is skipped when there is none)
//   E = (R_a^-1 R_b)^-1 (G_a^-1 G_b)              (R: result pose, G: ground-truth pose)
//   t_err = |trans(E)| / L,   r_err = acos(clamp((trace(rot(E)) - 1) / 2, -1, 1)) / L
//
// A sequence's score is the mean over its segments; the devkit's total over several sequences is
// the mean over all segments of all sequences (segment-weighted). Many papers publish the mean of
// per-sequence values instead; both are computed here and labelled.
// Reported units: t_err in %, r_err in deg / 100 m. In addition, the relative pose error at one
// frame (RPE_1) gives a number for snippets shorter than 100 m: for k = 1..N-1,
//   E_k = (R_{k-1}^-1 R_k)^-1 (G_{k-1}^-1 G_k), rpe_t = mean |trans(E_k)| (cm), rpe_r = mean angle (deg).
#include <cstddef>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::eval {

using geometry::Trajectory;

/// Parameters of the metric. The defaults are the devkit's; changing them makes the numbers
/// incomparable with the KITTI leaderboard.
struct MetricOptions {
  std::vector<double> lengths{100, 200, 300, 400, 500, 600, 700, 800};  ///< segment lengths, m
  int step_size = 10;  ///< first frames every step_size frames (one second at 10 Hz)
  /// The devkit accumulates the path length in single precision (vector<float>), which decides
  /// a segment's end frame when a distance lies within float rounding of dist(a) + L. true
  /// reproduces that; false uses doubles (as the common Python ports do). Errors themselves are
  /// always computed in double precision.
  bool float_distances = true;
};

/// One evaluated segment (the devkit's `errors` struct; errors per metre as the devkit stores them).
struct SegmentError {
  int first_frame = 0;
  int last_frame = 0;
  double length_m = 0;  ///< the nominal segment length L
  double t_err = 0;     ///< |trans(E)| / L, m/m
  double r_err = 0;     ///< rotation angle of E / L, rad/m
  double speed = 0;     ///< L / (0.1 (b - a + 1)), m/s as the devkit defines it
};

/// Scores in reporting units. Means over no segments (or no frame pairs) are NaN.
struct Metrics {
  std::size_t frames = 0;
  std::size_t segments = 0;
  double t_err_pct = 0;           ///< mean t_err over segments, %
  double r_err_deg_per_100m = 0;  ///< mean r_err over segments, deg / 100 m
  std::size_t rpe_pairs = 0;      ///< number of consecutive frame pairs in the RPE means
  double rpe_t_cm = 0;            ///< mean one-frame translation error, cm
  double rpe_r_deg = 0;           ///< mean one-frame rotation error, deg
};

/// Mean errors of the segments of one length (the devkit's per-length plot data).
struct LengthMetrics {
  double length_m = 0;
  std::size_t segments = 0;
  double t_err_pct = 0;
  double r_err_deg_per_100m = 0;
};

struct SequenceMetrics {
  std::string name;
  Metrics metrics;
  std::vector<LengthMetrics> per_length;  ///< one entry per option length, in order
  std::vector<SegmentError> segments;     ///< in devkit order (first frame, then length)
  double path_length_m = 0;               ///< ground-truth path length
};

struct Totals {
  Metrics pooled;                         ///< over all segments / frame pairs of all sequences (devkit total)
  Metrics mean_of_sequences;              ///< unweighted mean of the per-sequence values (NaN entries skipped)
  std::vector<LengthMetrics> per_length;  ///< pooled per segment length
};

/// dist(i): cumulative ground-truth path length (devkit trajectoryDistances).
std::vector<double> trajectory_distances(const Trajectory& poses, bool float_precision = true);
/// The first frame b >= a with dist(b) > dist(a) + len, or -1 (devkit lastFrameFromSegmentLength).
int last_frame_from_segment_length(const std::vector<double>& dist, int first_frame, double len,
                                   bool float_precision = true);
/// All segment errors of one sequence (devkit calcSequenceErrors). Throws InputError when the
/// trajectories differ in length.
std::vector<SegmentError> sequence_segment_errors(const Trajectory& gt_cam, const Trajectory& result_cam,
                                                  const MetricOptions& options = {});

/// The metric of one sequence (camera-frame poses, the same number of frames).
/// Throws InputError, naming `name`, when the lengths differ or a trajectory is empty.
SequenceMetrics evaluate_sequence(const std::string& name, const Trajectory& gt_cam, const Trajectory& result_cam,
                                  const MetricOptions& options = {});

/// Pools several sequences (segment-weighted total as the devkit, and the mean of sequences).
Totals pool(const std::vector<SequenceMetrics>& sequences, const MetricOptions& options = {});

}  // namespace debias::eval
