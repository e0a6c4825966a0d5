#pragma once
// Beyond the paper: whether a DOF's GP correction is worth applying, decided by cross-validation
// on the training sequences alone (nested inside the outer leave-one-sequence-out fold).
//
// For each training sequence j, the GP posterior is recomputed without j (hyperparameters, inducing
// inputs and standardisation fixed from the fit on all training sequences, which keeps this
// O(n m^2) per inner fold) and predicts j. Three candidates are scored:
//   gp       xi*(tau) = the GP mean,
//   constant xi*(tau) = the mean error of the other training sequences (a GP whose inputs carry
//                       no information converges to this),
//   none     xi*(tau) = 0 (no correction).
// The score is what the correction is for: the KITTI translational error of each inner held-out
// sequence after Algorithm 1 corrects this DOF alone. A candidate is chosen only if it improves
// those sequences consistently (paired t statistic of the per-sequence improvement over no
// correction > 2), the larger mean improvement winning; otherwise the DOF is left uncorrected.
// Where the sequences are too short for any 100 m segment, the squared norm of the residual
// low-passed over 10 kappa + 1 windows stands in (Algorithm 1 integrates the correction, so the
// slow part of the residual is what drifts), a more complex candidate winning by > 0.5 %.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "debias/gp/model.hpp"
#include "training_data.hpp"

namespace debias::pipeline {

enum class Correction { kGp, kConstant, kNone };
std::string to_string(Correction c);
Correction correction_from_string(const std::string& s);

struct Selection {
  Correction choice = Correction::kGp;
  /// By drift: mean improvement of t_err (percentage points) over no correction (none = 0);
  /// otherwise the low-passed residual norms (smaller is better).
  double score_gp = 0, score_constant = 0, score_none = 0;
  double t_gp = 0, t_constant = 0;  ///< paired t statistics of the improvement (by drift only)
  bool scored_by_drift = false;
};

/// Scores the three candidates by inner leave-one-sequence-out CV over `train` (at least two
/// sequences; with fewer the GP is kept) and returns the best. Drift scoring needs
/// attach_trajectories() on every element of `train`. Inner fits see their targets clipped like
/// the outer fit's (cv.target_clip, see clip_targets); they are scored on the unclipped errors. A
/// candidate replaces a simpler one only with a paired t statistic above cv.selection_min_t.
Selection select_correction(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                            const std::string& feature, int dof, int kappa, const CvStage& cv);

/// The correction's xi* under `choice`, given the GP's predicted mean for the same rows.
Eigen::VectorXd corrected_prediction(const gp::GpModel& model, Correction choice, const Eigen::VectorXd& gp_mean);

/// Centred moving average over `window` rows (shrinking at the ends).
Eigen::VectorXd moving_average(const Eigen::VectorXd& v, Eigen::Index window);

}  // namespace debias::pipeline
