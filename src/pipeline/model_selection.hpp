#pragma once
// Beyond the paper: whether, and how strongly, a DOF's correction is applied, decided by
// cross-validation on the training sequences alone (nested inside the outer leave-one-sequence-out
// fold), so that a correction which might make a trajectory worse is not applied.
//
// For each training sequence j, the GP posterior is recomputed without j (hyperparameters, inducing
// inputs and standardisation fixed from the fit on all training sequences, which keeps this
// O(n m^2) per inner fold) and predicts j. The candidates, each scaled by every factor of
// cv.selection_scales (shrinkage toward no correction):
//   gp       xi*(tau) = s * the GP mean,
//   constant xi*(tau) = s * the mean error of the other training sequences (a GP whose inputs carry
//                       no information converges to this),
//   none     xi*(tau) = 0.
// The score is what the correction is for: the KITTI translational error of each inner held-out
// sequence after Algorithm 1 corrects all DOF of the fold at once, relative to its uncorrected
// drift. A joint correction is admissible only if no inner held-out sequence gets worse by more
// than cv.selection_max_harm and the mean relative gain has a paired t statistic above
// cv.selection_min_t. Starting from no correction, each DOF in turn takes the candidate that gives
// the admissible joint correction with the largest mean gain (two passes over the DOF); a DOF no
// admissible candidate improves stays uncorrected. A step must also move the inner sequences'
// drift (mean relative change >= cv.selection_min_step): a candidate the inner drives cannot
// test is not taken. Fewer than cv.selection_min_sequences training sequences: uncorrected, with
// that reason. The largest effect the chosen correction had on an inner held-out drive
// (correction_effect) is kept, so that the stage applying it can scale it back on a drive it
// would move further (validated_effect_factor).
// Where the sequences are too short for any 100 m segment, the squared norm of the residual
// low-passed over 10 kappa + 1 windows stands in (Algorithm 1 integrates the correction, so the
// slow part of the residual is what drifts), a more complex candidate winning by > 0.5 %.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "debias/base/enum_names.hpp"
#include "debias/geometry/se3.hpp"
#include "debias/gp/model.hpp"
#include "training_data.hpp"

namespace debias::pipeline {

enum class Correction { kGp, kConstant, kNone };
const base::EnumNames<Correction>& correction_names();
std::string to_string(Correction c);
Correction correction_from_string(const std::string& s);

struct Selection {
  Correction choice = Correction::kGp;
  double scale = 1.0;  ///< the chosen candidate's factor (see cv.selection_scales)
  /// By drift: the mean relative gain of t_err over no correction (none = 0) of each kind's
  /// admissible candidate, else of its best one; otherwise the low-passed residual norms
  /// (smaller is better).
  double score_gp = 0, score_constant = 0, score_none = 0;
  double t_gp = 0, t_constant = 0;          ///< paired t statistics of those gains (by drift only)
  double worst_gp = 0, worst_constant = 0;  ///< their worst inner sequence's relative change
  double scale_gp = 1, scale_constant = 1;  ///< and their factors
  /// The joint correction of all DOF of the fold (by drift): its mean relative inner-CV gain, t
  /// statistic and worst inner sequence's relative change.
  double joint_gain = 0, joint_t = 0, joint_worst = 0;
  bool scored_by_drift = false;
  /// The largest correction effect (correction_effect) the joint correction had on an inner
  /// held-out sequence: how far the inner CV has seen it move a trajectory and still help.
  /// NaN where the effect was not measured (no correction, or no 100 m segment).
  double validated_effect = std::numeric_limits<double>::quiet_NaN();
  /// The same correction's effect on the sequence it is applied to (before validated_effect_factor).
  double target_effect = std::numeric_limits<double>::quiet_NaN();
  std::string reason;  ///< why this choice, in a sentence (stored beside it)
};

/// One DOF's inner leave-one-sequence-out predictions for the training sequences (rows tau =
/// kappa.. of each): the GP posterior without the sequence and the other sequences' mean error.
struct InnerPredictions {
  int dof = 0;
  std::vector<Eigen::VectorXd> gp, constant;
  /// With cv.selection_gated (and a gate > 0): the gate (cv.variance_gate) and each inner GP's
  /// latent predictive variance for the same rows, by which rows_of shrinks a GP candidate as
  /// assemble_xi_star shrinks the applied correction. 0 / empty: ungated.
  std::vector<Eigen::VectorXd> gp_var;
  double gate = 0.0;
};
InnerPredictions inner_predictions(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                                   const std::string& feature, int dof, const CvStage& cv);

/// Whether the variance gate shrinks a DOF's correction of this choice: every choice by default;
/// with cv.selection_gated a GP's only (a constant is not the GP's prediction, and the selection
/// validated it ungated).
inline bool gate_shrinks(Correction choice, const CvStage& cv) {
  return !cv.selection_gated || choice == Correction::kGp;
}

/// Chooses every DOF's correction of one fold jointly (coordinate ascent over the DOF, scored by
/// the drift of the inner held-out sequences under all DOF's corrections at once), see above.
/// One Selection per element of `inner`, in order.
std::vector<Selection> select_corrections(const std::vector<const SequenceData*>& train,
                                          const std::vector<InnerPredictions>& inner, int kappa, const CvStage& cv);

/// select_corrections() for one DOF alone.
/// Scores the three candidates by inner leave-one-sequence-out CV over `train` (at least two
/// sequences and cv.selection_min_sequences; with fewer: none) and returns the best. Drift scoring needs
/// attach_trajectories() on every element of `train`. Inner fits see their targets clipped like
/// the outer fit's (cv.target_clip, see clip_targets); they are scored on the unclipped errors. A
/// candidate replaces a simpler one only with a paired t statistic above cv.selection_min_t.
Selection select_correction(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                            const std::string& feature, int dof, int kappa, const CvStage& cv);

/// The constant candidate learned from `targets`, one DOF's errors of the sequences `train` stacked
/// as the fit sees them (stack_training: clipped by cv.target_clip): their mean
/// (ConstantModel::kPerWindow) or their sum over the summed window lengths, a rate per metre
/// (kPerMetre; 0 where the odometry never moved).
double constant_level(const Eigen::VectorXd& targets, const std::vector<const SequenceData*>& train,
                      ConstantModel model);

/// That constant's prediction for the windows of `d`: `level` for every row, or `level` times the
/// window's length.
Eigen::VectorXd constant_prediction(double level, ConstantModel model, const SequenceData& d);

/// The correction's xi* under `choice` and its factor `scale`, given the GP's and the constant's
/// predictions for the same rows.
Eigen::VectorXd corrected_prediction(const Eigen::VectorXd& constant, Correction choice, const Eigen::VectorXd& gp_mean,
                                     double scale = 1.0);

/// How far a correction moves a trajectory: the KITTI t_err (%) of `q`'s odometry corrected by
/// Algorithm 1 with `rows` (tau = kappa..), measured against the uncorrected odometry instead of
/// the ground truth. Needs no ground truth, so it is known for a sequence to be corrected as well
/// as for the training ones. NaN without a 100 m segment.
double correction_effect(const SequenceData& q, const std::vector<geometry::Vec6>& rows, int kappa);

/// Do no harm beyond what was tested: the factor (<= 1) that keeps a correction whose effect on
/// the sequence to be corrected is `effect` within `limit` times the largest effect the inner CV
/// validated (`validated`); 1 where either is unknown or limit is 0 (off). The inner CV vouches
/// for a correction only on drives it moves about as far as it moved the inner held-out ones; a
/// drive it moves further (a GP extrapolating, a roll correction on a drive that turns more than
/// the training drives) gets the correction scaled back to that size.
double validated_effect_factor(double effect, double validated, double limit);

/// Centred moving average over `window` rows (shrinking at the ends).
Eigen::VectorXd moving_average(const Eigen::VectorXd& v, Eigen::Index window);

}  // namespace debias::pipeline
