#pragma once
// The calibrate stage's test (stage_calibrate.cpp): whether the training drives' nested runs
// support applying the other drives' per-laser calibration to a held-out drive.
#include <optional>
#include <string>
#include <vector>

#include "debias/correction/correction.hpp"
#include "debias/geometry/se3.hpp"
#include "debias/pipeline/job.hpp"
#include "debias/pipeline/stages.hpp"

namespace debias::pipeline {

struct CalibrationDecision {
  bool accepted = false;
  double mean_gain = 0;  ///< mean over the training drives of 1 - calibrated / plain drift
  double t = 0;          ///< its paired t statistic
  double worst = 0;      ///< the largest relative drift change of a training drive (> 0: made worse)
  double bound = 0;      ///< the predictive upper bound of a new drive's relative change (harm_level)
  std::string reason;    ///< why, in a sentence
};

/// The devkit's total t_err (%) of a drive's trajectory (T_w_s) against its ground truth; NaN
/// without a 100 m segment.
double drive_drift(const SequenceSource& seq, const geometry::Trajectory& poses);

/// A drive's remaining kappa-window errors summed over its windows, and the windows' summed
/// length (pipeline::window_lengths): their ratio is the error per metre it drove.
struct ErrorSum {
  geometry::Vec6 xi = geometry::Vec6::Zero();
  double length = 0.0;
};
ErrorSum error_sum(const geometry::Trajectory& truth, const geometry::Trajectory& poses, int kappa);

/// The error per metre of `drives`. Without `shrink` their summed errors over their summed
/// length. With it, per DOF, the median drive's rate m (one drive whose odometry failed does not
/// set it) shrunk toward zero by how much the drives' rates disagree: a new drive is one more
/// draw, and m^3 / (m^2 + s^2 (1 + 1/n)) minimizes its expected squared residual (s the spread of
/// the n drives' rates). Fewer than two drives give no spread: zero then.
geometry::Vec6 pooled_error_rate(const std::vector<ErrorSum>& drives, bool shrink);

/// Algorithm 1 with an error per metre on `dofs`: each window's prediction is `rate` times the
/// window's length (as stages.cv.constant: per_metre), the other DOF zero.
geometry::Trajectory with_error_rate(const geometry::Trajectory& poses, const geometry::Vec6& rate,
                                     const std::vector<correction::Dof>& dofs, int kappa);

/// How steeply a drive climbs, from its odometry alone (no ground truth): over its kappa windows
/// longer than a metre, the mean |rise| over distance travelled (world z up).
double mean_climb(const geometry::Trajectory& odometry, int kappa);

/// The drives (indices into `climbs`) climbing within `ratio` times `climb` either way (every
/// drive with ratio 0), `skip` left out: those whose remaining error per metre is taken for a
/// drive that climbs `climb`. On slopes the remaining error per metre is another one than on the
/// flat (the suite's hills and KITTI 08 stretches: results/suite/calibration.md).
std::vector<std::size_t> drives_climbing_alike(const std::vector<double>& climbs, double climb, double ratio,
                                               std::optional<std::size_t> skip = std::nullopt);

/// A candidate that refines another (the per-metre constant on top of the calibration) is taken
/// only where the one it refines helps the training drives on average (`base`'s mean gain
/// positive with a paired t of c.min_t, its other checks not needed): `refined`, refused with the
/// reason otherwise. On an almost ideal sensor the calibration alone makes the drives worse and a
/// constant on top of it follows noise.
CalibrationDecision refine_decision(const CalibrationDecision& base, CalibrationDecision refined,
                                    const CalibrateStage& c);

/// complete, stale or missing for the calibrate stage's fold files of this job; off when disabled.
std::string calibrate_state(const StageContext& ctx);

/// complete, stale or missing for the calibrate stage's file of one sequence (the fold holding
/// it out, or a drive without ground truth's run); n/a when the stage is off.
std::string calibrate_fold_state(const StageContext& ctx, const SequenceSource& seq);

/// Whether a sequence unit's part of the calibrate stage is done: its drive's equations at its
/// truth (true when the stage is off or the sequence has no ground truth).
bool calibrate_equations_done(const Job& job, const SequenceSource& seq);

/// `plain[i]`, `calibrated[i]`: training drive i's t_err without and with the calibration of
/// the drives other than it and the held-out one. Drives without a defined drift (no 100 m
/// segment) are left out. Accepted when at least min_sequences - 1 drives count, none got worse
/// by more than max_harm, the mean gain has a t of at least min_t and the Student-t predictive
/// bound of a new drive's change (at harm_level) stays within max_harm too.
CalibrationDecision decide_calibration(const std::vector<double>& plain, const std::vector<double>& calibrated,
                                       const CalibrateStage& c);

}  // namespace debias::pipeline
