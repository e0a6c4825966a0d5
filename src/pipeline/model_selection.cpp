#include "model_selection.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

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

Eigen::VectorXd corrected_prediction(const gp::GpModel& model, Correction choice, const Eigen::VectorXd& gp_mean,
                                     double scale) {
  switch (choice) {
    case Correction::kGp:
      return scale * gp_mean;
    case Correction::kConstant:
      return Eigen::VectorXd::Constant(gp_mean.size(), scale * model.y_mean);
    case Correction::kNone:
      return Eigen::VectorXd::Zero(gp_mean.size());
  }
  return gp_mean;
}

namespace {

std::string fmt_number(double v) { return fmt::format("{:.3g}", v); }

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

/// Mean and paired t statistic of the relative drift gain `1 - candidate / none` over the
/// sequences where both are defined and the uncorrected drift is positive, and the worst relative
/// change `candidate / none - 1` among them ({0, 0, 0, 0} with fewer than two such sequences).
struct RelativeGain {
  double mean = 0, t = 0, worst = 0;
  std::size_t sequences = 0;
};
RelativeGain relative_gain(const std::vector<double>& none, const std::vector<double>& candidate) {
  std::vector<double> g;
  RelativeGain out;
  for (std::size_t j = 0; j < none.size(); ++j) {
    if (!std::isfinite(none[j]) || !std::isfinite(candidate[j]) || none[j] <= 0) continue;
    g.push_back(1.0 - candidate[j] / none[j]);
    out.worst = g.size() == 1 ? -g.back() : std::max(out.worst, -g.back());
  }
  out.sequences = g.size();
  if (g.size() < 2) return {};
  double var = 0;
  for (double v : g) out.mean += v;
  out.mean /= static_cast<double>(g.size());
  for (double v : g) var += (v - out.mean) * (v - out.mean);
  var /= static_cast<double>(g.size() - 1);
  const double se = std::sqrt(var / static_cast<double>(g.size()));
  out.t = se > 0 ? out.mean / se : (out.mean > 0 ? 1e9 : 0.0);
  return out;
}

std::vector<Eigen::VectorXd> scaled(const std::vector<Eigen::VectorXd>& pred, double scale) {
  std::vector<Eigen::VectorXd> out;
  for (const auto& p : pred) out.push_back(scale * p);
  return out;
}

}  // namespace

Selection select_correction(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                            const std::string& feature, int dof, int kappa, const CvStage& cv) {
  Selection s;
  if (train.size() < static_cast<std::size_t>(std::max(2, cv.selection_min_sequences))) {
    // Refuse rather than guess: too few training sequences to show a correction does no harm.
    s.choice = Correction::kNone;
    s.reason = std::to_string(train.size()) + " training sequences, fewer than stages.cv.selection_min_sequences = " +
               std::to_string(cv.selection_min_sequences) + ": left uncorrected";
    return s;
  }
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
    struct Kind {
      Correction choice;
      const std::vector<Eigen::VectorXd>* pred;
      double *score, *t, *worst, *scale;
    };
    const Kind kinds[] = {
        {Correction::kConstant, &pred_constant, &s.score_constant, &s.t_constant, &s.worst_constant, &s.scale_constant},
        {Correction::kGp, &pred_gp, &s.score_gp, &s.t_gp, &s.worst_gp, &s.scale_gp}};
    double best = 0.0;
    std::size_t scored = 0;
    for (const Kind& k : kinds) {
      struct Scored {
        RelativeGain gain;
        double scale;
      };
      std::optional<Scored> best_admissible, best_any;
      for (double scale : cv.selection_scales) {
        const RelativeGain g = relative_gain(none, drift_after(train, scaled(*k.pred, scale), dof, kappa));
        scored = std::max(scored, g.sequences);
        if (g.sequences < 2) continue;
        // Do no harm: every inner held-out sequence within selection_max_harm of its uncorrected
        // drift, and a gain larger than its own uncertainty (paired t above selection_min_t).
        const bool admissible = g.worst <= cv.selection_max_harm && g.t > cv.selection_min_t && g.mean > 0;
        if (!best_any || g.mean > best_any->gain.mean) best_any = Scored{g, scale};
        if (admissible && (!best_admissible || g.mean > best_admissible->gain.mean)) best_admissible = Scored{g, scale};
      }
      // Recorded: the admissible candidate of this kind, else its best one (so the store says why not).
      if (const auto& rec = best_admissible ? best_admissible : best_any) {
        *k.score = rec->gain.mean, *k.t = rec->gain.t, *k.worst = rec->gain.worst, *k.scale = rec->scale;
      }
      if (best_admissible && best_admissible->gain.mean > best) {
        best = best_admissible->gain.mean, s.choice = k.choice, s.scale = best_admissible->scale;
      }
    }
    s.scored_by_drift = scored >= 2;
    if (s.scored_by_drift) {
      s.score_none = 0.0;
      if (s.choice == Correction::kNone) {
        s.reason = "no candidate improved the inner held-out sequences' drift consistently (paired t > " +
                   fmt_number(cv.selection_min_t) + ") without making one worse by more than " +
                   fmt_number(100.0 * cv.selection_max_harm) + " %";
      } else {
        s.reason = to_string(s.choice) + " scaled by " + fmt_number(s.scale) + ": inner-CV drift gain " +
                   fmt_number(100.0 * best) + " %, no inner sequence worse by more than " +
                   fmt_number(100.0 * cv.selection_max_harm) + " %";
      }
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
  s.reason = "no sequence has a 100 m segment: chosen by the low-passed residual";
  return s;
}

}  // namespace debias::pipeline
