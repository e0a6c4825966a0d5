#pragma once
// The calibrate stage's test (stage_calibrate.cpp): whether the training drives' nested runs
// support applying the other drives' per-laser calibration to a held-out drive.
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

/// Algorithm 1 with an error per metre on `dofs`: each window's prediction is `rate` times the
/// window's length (as stages.cv.constant: per_metre), the other DOF zero.
geometry::Trajectory with_error_rate(const geometry::Trajectory& poses, const geometry::Vec6& rate,
                                     const std::vector<correction::Dof>& dofs, int kappa);

/// A candidate that refines another (the per-metre constant on top of the calibration) is taken
/// only where the one it refines passed its own test: `refined`, refused with the reason where
/// `base` was refused.
CalibrationDecision refine_decision(const CalibrationDecision& base, CalibrationDecision refined);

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
