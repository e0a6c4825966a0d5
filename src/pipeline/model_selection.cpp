#include "model_selection.hpp"

#include <algorithm>
#include <cmath>

#include "debias/correction/correction.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/gp/vfe.hpp"
#include "debias/io/error.hpp"
#include "debias/io/kitti.hpp"
#include "inputs.hpp"

namespace debias::pipeline {

std::string to_string(Correction c) {
  switch (c) {
    case Correction::kGp:
      return "gp";
    case Correction::kConstant:
      return "constant";
    case Correction::kNone:
      return "none";
  }
  return "gp";
}

Correction correction_from_string(const std::string& s) {
  if (s == "gp") return Correction::kGp;
  if (s == "constant") return Correction::kConstant;
  if (s == "none") return Correction::kNone;
  throw InputError("unknown correction choice '" + s + "' (gp, constant, none)");
}

Eigen::VectorXd moving_average(const Eigen::VectorXd& v, Eigen::Index window) {
  return centred_moving_average(v, static_cast<int>(window)).col(0);
}

Eigen::VectorXd corrected_prediction(const gp::GpModel& model, Correction choice, const Eigen::VectorXd& gp_mean) {
  switch (choice) {
    case Correction::kGp:
      return gp_mean;
    case Correction::kConstant:
      return Eigen::VectorXd::Constant(gp_mean.size(), model.y_mean);
    case Correction::kNone:
      return Eigen::VectorXd::Zero(gp_mean.size());
  }
  return gp_mean;
}

namespace {

/// KITTI t_err (%) of each sequence after correcting DOF `dof` with `xi` (one vector per
/// sequence, rows tau = kappa..); NaN for a sequence without a 100 m segment.
std::vector<double> drift_after(const std::vector<const SequenceData*>& seqs, const std::vector<Eigen::VectorXd>& xi,
                                int dof, int kappa) {
  std::vector<double> out;
  for (std::size_t j = 0; j < seqs.size(); ++j) {
    const SequenceData& q = *seqs[j];
    std::vector<geometry::Vec6> rows(static_cast<std::size_t>(xi[j].size()), geometry::Vec6::Zero());
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i](dof) = xi[j](static_cast<Eigen::Index>(i));
    const auto corrected = correction::apply_correction(q.odometry, rows, kappa);
    out.push_back(eval::evaluate_sequence(q.name, io::velodyne_to_camera(q.ground_truth, q.Tr),
                                          io::velodyne_to_camera(corrected, q.Tr))
                      .metrics.t_err_pct);
  }
  return out;
}

/// Mean and paired t statistic of the improvement `none - candidate` over the sequences where
/// both are defined ({0, 0} with fewer than two).
std::pair<double, double> paired_improvement(const std::vector<double>& none, const std::vector<double>& candidate) {
  std::vector<double> d;
  for (std::size_t j = 0; j < none.size(); ++j)
    if (std::isfinite(none[j]) && std::isfinite(candidate[j])) d.push_back(none[j] - candidate[j]);
  if (d.size() < 2) return {0.0, 0.0};
  double mean = 0, var = 0;
  for (double v : d) mean += v;
  mean /= static_cast<double>(d.size());
  for (double v : d) var += (v - mean) * (v - mean);
  var /= static_cast<double>(d.size() - 1);
  const double se = std::sqrt(var / static_cast<double>(d.size()));
  return {mean, se > 0 ? mean / se : (mean > 0 ? 1e9 : 0.0)};
}

}  // namespace

Selection select_correction(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                            const std::string& feature, int dof, int kappa, const CvStage& cv) {
  Selection s;
  if (train.size() < 2) return s;
  // The inducing inputs the inner posteriors use: the model's own for VFE; for exact and subset
  // fits a k-means++ selection of their basis (the gate needs a cheap posterior, not the exact one).
  const Eigen::MatrixXd Z = model.method == gp::Method::Vfe || model.basis.rows() <= 256
                                ? model.basis
                                : gp::select_inducing_kmeanspp(model.basis, 256, 1);
  std::vector<Eigen::VectorXd> truth, pred_gp, pred_constant, pred_none;
  for (std::size_t j = 0; j < train.size(); ++j) {
    std::vector<const SequenceData*> rest;
    for (std::size_t k = 0; k < train.size(); ++k)
      if (k != j) rest.push_back(train[k]);
    Eigen::MatrixXd X, Xj;
    Eigen::VectorXd y, yj;
    stack_training(rest, feature, dof, cv.target_clip, X, y);
    stack({train[j]}, feature, dof, Xj, yj);
    const Eigen::MatrixXd Xs = (X.rowwise() - model.x_mean).array().rowwise() / model.x_scale.array();
    const Eigen::VectorXd ys = (y.array() - model.y_mean) / model.y_scale;
    const auto post = gp::vfe_posterior(Xs, ys, Z, model.hyper_std);
    Eigen::VectorXd gp_pred;
    if (post) {
      gp::GpModel inner = model;
      inner.basis = Z;
      inner.weights = post->weights;
      gp_pred = inner.predict_mean(Xj);
    } else {
      gp_pred = model.predict_mean(Xj);  // a failed inner factorisation falls back to the full fit
    }
    pred_gp.push_back(gp_pred);
    pred_constant.push_back(Eigen::VectorXd::Constant(yj.size(), y.mean()));
    pred_none.push_back(Eigen::VectorXd::Zero(yj.size()));
    truth.push_back(std::move(yj));
  }
  const bool have_trajectories =
      std::all_of(train.begin(), train.end(), [](const SequenceData* q) { return !q->odometry.empty(); });
  s.choice = Correction::kNone;
  if (have_trajectories) {
    const auto none = drift_after(train, pred_none, dof, kappa);
    const auto constant = drift_after(train, pred_constant, dof, kappa);
    const auto gp = drift_after(train, pred_gp, dof, kappa);
    const auto [gain_constant, t_constant] = paired_improvement(none, constant);
    const auto [gain_gp, t_gp] = paired_improvement(none, gp);
    s.scored_by_drift = std::any_of(none.begin(), none.end(), [](double v) { return std::isfinite(v); });
    if (s.scored_by_drift) {
      s.score_none = 0.0, s.score_constant = gain_constant, s.score_gp = gain_gp;
      s.t_constant = t_constant, s.t_gp = t_gp;
      // A candidate must beat no correction by more than its own uncertainty (paired t above
      // selection_min_t; 1 is the one-standard-error rule); of those, the larger mean gain wins.
      double best = 0.0;
      const double min_t = cv.selection_min_t;
      if (t_constant > min_t && gain_constant > best) s.choice = Correction::kConstant, best = gain_constant;
      if (t_gp > min_t && gain_gp > best) s.choice = Correction::kGp;
      return s;
    }
  }
  const Eigen::Index window = 10 * kappa + 1;
  const auto low_pass_residual = [&](const std::vector<Eigen::VectorXd>& pred) {
    double sum = 0;
    for (std::size_t j = 0; j < truth.size(); ++j) sum += moving_average(truth[j] - pred[j], window).squaredNorm();
    return sum;
  };
  s.score_gp = low_pass_residual(pred_gp);
  s.score_constant = low_pass_residual(pred_constant);
  s.score_none = low_pass_residual(pred_none);
  constexpr double kMargin = 0.995;  // without segments: a more complex candidate must be clearly better
  double best = s.score_none;
  if (s.score_constant < kMargin * best) s.choice = Correction::kConstant, best = s.score_constant;
  if (s.score_gp < kMargin * best) s.choice = Correction::kGp;
  return s;
}

}  // namespace debias::pipeline
