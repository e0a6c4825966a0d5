#include "model_selection.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <boost/math/distributions/students_t.hpp>
#include <cstdlib>

#include "debias/base/error.hpp"
#include "debias/correction/correction.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/gp/vfe.hpp"
#include "debias/io/kitti.hpp"
#include "inputs.hpp"
#include "stage_common.hpp"

namespace debias::pipeline {

const base::EnumNames<Correction>& correction_names() {
  static const base::EnumNames<Correction> n{
      {{Correction::kGp, {"gp"}}, {Correction::kConstant, {"constant"}}, {Correction::kNone, {"none"}}}};
  return n;
}
std::string to_string(Correction c) { return correction_names().to(c); }
Correction correction_from_string(const std::string& s) { return correction_names().parse(s, "correction choice"); }

Eigen::VectorXd moving_average(const Eigen::VectorXd& v, Eigen::Index window) {
  return centred_moving_average(v, static_cast<int>(window)).col(0);
}

double constant_level(const Eigen::VectorXd& targets, const std::vector<const SequenceData*>& train,
                      ConstantModel model) {
  if (model == ConstantModel::kPerWindow) return targets.mean();
  double metres = 0;
  for (const auto* s : train) metres += s->window_length.sum();
  return metres > 0 ? targets.sum() / metres : 0.0;
}

Eigen::VectorXd constant_prediction(double level, ConstantModel model, const SequenceData& d) {
  if (model == ConstantModel::kPerWindow) return Eigen::VectorXd::Constant(d.window_length.size(), level);
  return level * d.window_length;
}

Eigen::VectorXd corrected_prediction(const Eigen::VectorXd& constant, Correction choice, const Eigen::VectorXd& gp_mean,
                                     double scale) {
  switch (choice) {
    case Correction::kGp:
      return scale * gp_mean;
    case Correction::kConstant:
      return scale * constant;
    case Correction::kNone:
      return Eigen::VectorXd::Zero(gp_mean.size());
  }
  return gp_mean;
}

double correction_effect(const SequenceData& q, const std::vector<geometry::Vec6>& rows, int kappa) {
  const auto corrected = correction::apply_correction(q.odometry, rows, kappa);
  return eval::evaluate_sequence(q.name, io::velodyne_to_camera(q.odometry, q.Tr),
                                 io::velodyne_to_camera(corrected, q.Tr))
      .metrics.t_err_pct;
}

double validated_effect_factor(double effect, double validated, double limit) {
  if (limit <= 0 || !std::isfinite(effect) || !std::isfinite(validated) || effect <= limit * validated) return 1.0;
  return limit * validated / effect;
}

namespace {

std::string fmt_number(double v) { return fmt::format("{:.3g}", v); }

/// KITTI t_err (%) of each sequence after Algorithm 1 with `rows` (one xi* list per sequence,
/// rows tau = kappa..); NaN for a sequence without a 100 m segment.
std::vector<double> drift_after(const std::vector<const SequenceData*>& seqs,
                                const std::vector<std::vector<geometry::Vec6>>& rows, int kappa) {
  std::vector<double> out;
  for (std::size_t j = 0; j < seqs.size(); ++j) {
    const SequenceData& q = *seqs[j];
    const auto corrected = correction::apply_correction(q.odometry, rows[j], kappa);
    out.push_back(eval::evaluate_sequence(q.name, io::velodyne_to_camera(q.ground_truth, q.Tr),
                                          io::velodyne_to_camera(corrected, q.Tr))
                      .metrics.t_err_pct);
  }
  return out;
}

/// The largest effect (correction_effect) the joint correction `rows` has on a sequence of
/// `seqs`; NaN where none has a 100 m segment.
double largest_effect(const std::vector<const SequenceData*>& seqs,
                      const std::vector<std::vector<geometry::Vec6>>& rows, int kappa) {
  double largest = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t j = 0; j < seqs.size(); ++j) {
    const double e = correction_effect(*seqs[j], rows[j], kappa);
    if (std::isfinite(e) && !(e <= largest)) largest = e;
  }
  return largest;
}

/// Mean and paired t statistic of the relative drift gain `1 - candidate / none` over the
/// sequences where both are defined and the uncorrected drift is positive, and the worst relative
/// change `candidate / none - 1` among them (all zero with fewer than two such sequences).
struct RelativeGain {
  double mean = 0, t = 0, worst = 0;
  double sd = 0;  ///< of the per-sequence relative gains
  std::size_t sequences = 0;
};
RelativeGain relative_gain(const std::vector<double>& none, const std::vector<double>& candidate) {
  std::vector<double> g;
  for (std::size_t j = 0; j < none.size(); ++j) {
    if (!std::isfinite(none[j]) || !std::isfinite(candidate[j]) || none[j] <= 0) continue;
    g.push_back(1.0 - candidate[j] / none[j]);
  }
  RelativeGain out;
  out.sequences = g.size();
  if (g.size() < 2) return out;
  out.worst = -*std::min_element(g.begin(), g.end());
  double var = 0;
  for (double v : g) out.mean += v;
  out.mean /= static_cast<double>(g.size());
  for (double v : g) var += (v - out.mean) * (v - out.mean);
  var /= static_cast<double>(g.size() - 1);
  out.sd = std::sqrt(var);
  const double se = std::sqrt(var / static_cast<double>(g.size()));
  out.t = se > 0 ? out.mean / se : (out.mean > 0 ? 1e9 : 0.0);
  return out;
}

/// One DOF's applied candidate in a joint correction.
struct Candidate {
  Correction choice = Correction::kNone;
  double scale = 0.0;
  bool operator==(const Candidate&) const = default;
};

/// The xi* rows of every training sequence for a joint correction `state` (one per DOF).
std::vector<std::vector<geometry::Vec6>> rows_of(const std::vector<const SequenceData*>& train,
                                                 const std::vector<InnerPredictions>& inner,
                                                 const std::vector<Candidate>& state) {
  std::vector<std::vector<geometry::Vec6>> rows;
  for (std::size_t j = 0; j < train.size(); ++j) {
    rows.emplace_back(static_cast<std::size_t>(train[j]->xi.rows()), geometry::Vec6::Zero());
    for (std::size_t k = 0; k < inner.size(); ++k) {
      if (state[k].choice == Correction::kNone) continue;
      const bool gp = state[k].choice == Correction::kGp;
      const Eigen::VectorXd& p = gp ? inner[k].gp[j] : inner[k].constant[j];
      // As assemble_xi_star shrinks the applied rows: a GP's by its variance, a constant not at all.
      const bool gated = gp && !inner[k].gp_var.empty();
      for (std::size_t i = 0; i < rows[j].size(); ++i) {
        const auto at = static_cast<Eigen::Index>(i);
        const double m = state[k].scale * p(at);
        const double w = gated ? variance_gate_weight(m, inner[k].gp_var[j](at), inner[k].gate) : 1.0;
        rows[j][i](inner[k].dof) += w * m;
      }
    }
  }
  return rows;
}

/// Per DOF, by the low-passed residual, for sequences too short for the KITTI metric.
Selection select_by_low_pass(const std::vector<const SequenceData*>& train, const InnerPredictions& inner, int kappa) {
  Selection s;
  s.choice = Correction::kNone;
  const Eigen::Index window = 10 * kappa + 1;
  const auto residual = [&](const std::vector<Eigen::VectorXd>* pred) {
    double sum = 0;
    for (std::size_t j = 0; j < train.size(); ++j) {
      const Eigen::VectorXd truth = train[j]->xi.col(inner.dof);
      sum += moving_average(pred ? Eigen::VectorXd(truth - (*pred)[j]) : truth, window).squaredNorm();
    }
    return sum;
  };
  s.score_gp = residual(&inner.gp);
  s.score_constant = residual(&inner.constant);
  s.score_none = residual(nullptr);
  constexpr double kMargin = 0.995;  // without segments: a more complex candidate must be clearly better
  double best = s.score_none;
  if (s.score_constant < kMargin * best) s.choice = Correction::kConstant, best = s.score_constant;
  if (s.score_gp < kMargin * best) s.choice = Correction::kGp;
  s.reason = "no sequence has a 100 m segment: chosen by the low-passed residual";
  return s;
}

using JointDrift = std::function<std::vector<double>(const std::vector<Candidate>&)>;

// Do no harm: a joint correction is admissible only if no inner held-out sequence's drift grows
// by more than selection_max_harm and its mean relative gain has a paired t above
// selection_min_t. The held-out sequence is one more draw from the population the inner
// sequences sample: its relative change is predicted as mean + q sd sqrt(1 + 1/n) with q the
// Student-t quantile at selection_harm_level (n - 1 degrees of freedom), and that bound must not
// exceed the harm budget either. With few sequences q is large, so only a correction that helps
// every inner sequence by a similar amount passes.
bool admissible(const RelativeGain& g, const CvStage& cv) {
  if (g.sequences < 2 || g.mean <= 0 || g.t <= cv.selection_min_t || g.worst > cv.selection_max_harm) return false;
  const double n = static_cast<double>(g.sequences);
  const double q = boost::math::quantile(boost::math::students_t(n - 1.0), cv.selection_harm_level);
  return -g.mean + q * g.sd * std::sqrt(1.0 + 1.0 / n) <= cv.selection_max_harm;
}

// A step of the ascent (one DOF's candidate changed) must have been tested by the inner CV: it
// has to move the inner held-out sequences' drift, by a mean |trial / current - 1| of at least
// selection_min_step, besides raising the joint gain. Without it a DOF whose correction does not
// move the inner drives at all (roll on straight drives: a roll error tilts the translation only
// where the vehicle turns) is taken on a rounding difference, and then applied, untested, to a
// held-out drive that turns (worlds-mixed-speed's loop, results/suite/README.md).
bool step_tested(const std::vector<double>& current, const std::vector<double>& trial, const CvStage& cv) {
  double moved = 0;
  std::size_t n = 0;
  for (std::size_t j = 0; j < current.size(); ++j) {
    if (!std::isfinite(current[j]) || !std::isfinite(trial[j]) || current[j] <= 0) continue;
    moved += std::abs(trial[j] / current[j] - 1.0);
    ++n;
  }
  return n >= 2 && moved / static_cast<double>(n) >= cv.selection_min_step;
}

// DOF are coupled (a pitch error tilts the translation, so z alone may only help beside pitch),
// hence coordinate ascent over the DOF on the joint drift, two passes. Returns the gain of the
// final `state`.
RelativeGain coordinate_ascent(std::vector<Candidate>& state, const std::vector<double>& none, const JointDrift& drift,
                               const std::vector<InnerPredictions>& inner, const CvStage& cv) {
  std::vector<Candidate> options = {{Correction::kNone, 0.0}};
  for (Correction c : {Correction::kConstant, Correction::kGp})
    for (double scale : cv.selection_scales) options.push_back({c, scale});
  RelativeGain current;
  std::vector<double> current_drift = none;
  for (int pass = 0; pass < 2; ++pass) {
    bool changed = false;
    for (std::size_t k = 0; k < inner.size(); ++k) {
      for (const Candidate& option : options) {
        if (option == state[k]) continue;
        auto trial = state;
        trial[k] = option;
        if (std::ranges::all_of(trial, [](const Candidate& c) { return c.choice == Correction::kNone; })) continue;
        const auto d = drift(trial);
        const RelativeGain g = relative_gain(none, d);
        if (spdlog::should_log(spdlog::level::debug)) {
          std::string per;
          for (std::size_t j = 0; j < d.size(); ++j) per += fmt::format(" {:+.1f}", 100.0 * (d[j] / none[j] - 1.0));
          spdlog::debug("selection: dof {} {} x{}: gain {:.3f} t {:.2f} worst {:+.3f}; inner changes (%){}",
                        inner[k].dof, to_string(option.choice), option.scale, g.mean, g.t, g.worst, per);
        }
        if (admissible(g, cv) && g.mean > current.mean && step_tested(current_drift, d, cv))
          state = trial, current = g, current_drift = d, changed = true;
      }
    }
    if (!changed) break;
  }
  return current;
}

// For the record: DOF k's best constant and GP given the other DOF's choices in `state`.
void score_alternatives(Selection& s, std::size_t k, const std::vector<Candidate>& state,
                        const std::vector<double>& none, const JointDrift& drift, const CvStage& cv) {
  for (Correction c : {Correction::kConstant, Correction::kGp}) {
    double* score = c == Correction::kGp ? &s.score_gp : &s.score_constant;
    double* t = c == Correction::kGp ? &s.t_gp : &s.t_constant;
    double* worst = c == Correction::kGp ? &s.worst_gp : &s.worst_constant;
    double* scale = c == Correction::kGp ? &s.scale_gp : &s.scale_constant;
    *score = -1e300;
    for (double f : cv.selection_scales) {
      auto trial = state;
      trial[k] = {c, f};
      const RelativeGain g = relative_gain(none, drift(trial));
      if (g.mean > *score) *score = g.mean, *t = g.t, *worst = g.worst, *scale = f;
    }
  }
}

std::string selection_reason(const Selection& s, const RelativeGain& joint, const CvStage& cv) {
  if (s.choice == Correction::kNone)
    return "no correction of this DOF improved the inner held-out sequences' drift consistently (paired t > " +
           fmt_number(cv.selection_min_t) + ") while neither one of them nor the predicted held-out sequence (" +
           fmt_number(100.0 * cv.selection_harm_level) + " % bound) got worse by more than " +
           fmt_number(100.0 * cv.selection_max_harm) + " %";
  return to_string(s.choice) + " scaled by " + fmt_number(s.scale) + "; with the other DOF's choices the " +
         "inner-CV drift gain is " + fmt_number(100.0 * joint.mean) + " % (t " + fmt_number(joint.t) +
         "), neither an inner sequence nor the predicted held-out one worse by more than " +
         fmt_number(100.0 * cv.selection_max_harm) + " %";
}

}  // namespace

InnerPredictions inner_predictions(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                                   const std::string& feature, int dof, const CvStage& cv) {
  InnerPredictions out;
  out.dof = dof;
  out.gate = cv.selection_gated ? cv.variance_gate : 0.0;
  // The inducing inputs the inner posteriors use: the model's own for VFE; for exact and subset
  // fits a k-means++ selection of their basis (the inner folds need a cheap posterior).
  const Eigen::MatrixXd Z = model.method == gp::Method::Vfe || model.basis.rows() <= 256
                                ? model.basis
                                : gp::select_inducing_kmeanspp(model.basis, 256, 1);
  for (std::size_t j = 0; j < train.size(); ++j) {
    std::vector<const SequenceData*> rest;
    for (std::size_t k = 0; k < train.size(); ++k)
      if (k != j) rest.push_back(train[k]);
    Eigen::MatrixXd X, Xj;
    Eigen::VectorXd y, yj;
    stack_training(rest, feature, dof, cv.target_clip, X, y);
    stack({train[j]}, feature, dof, Xj, yj);
    // The inner GP's prior mean is the other sequences' mean, not the full fit's: that one has
    // seen sequence j, and its offset would leak j's bias into j's prediction.
    gp::GpModel held_out = model;
    held_out.y_mean = y.mean();
    const Eigen::MatrixXd Xs = (X.rowwise() - model.x_mean).array().rowwise() / model.x_scale.array();
    const Eigen::VectorXd ys = (y.array() - held_out.y_mean) / model.y_scale;
    if (const auto post = gp::vfe_posterior(Xs, ys, Z, model.hyper_std)) {
      held_out.basis = Z;
      held_out.weights = post->weights;
      held_out.V = post->V;
    } else {
      held_out = model;  // a failed inner factorisation falls back to the full fit
    }
    if (out.gate > 0.0) {
      Eigen::VectorXd mean, var;
      held_out.predict(Xj, mean, var);
      out.gp.push_back(mean);
      out.gp_var.push_back(var);
    } else {
      out.gp.push_back(held_out.predict_mean(Xj));
    }
    out.constant.push_back(constant_prediction(constant_level(y, rest, cv.constant), cv.constant, *train[j]));
  }
  return out;
}

std::vector<Selection> select_corrections(const std::vector<const SequenceData*>& train,
                                          const std::vector<InnerPredictions>& inner, int kappa, const CvStage& cv) {
  std::vector<Selection> out(inner.size());
  for (auto& s : out) s.choice = Correction::kNone;
  if (train.size() < static_cast<std::size_t>(std::max(2, cv.selection_min_sequences))) {
    // Refuse rather than guess: too few training sequences to show a correction does no harm.
    for (auto& s : out)
      s.reason = std::to_string(train.size()) + " training sequences, fewer than stages.cv.selection_min_sequences = " +
                 std::to_string(cv.selection_min_sequences) + ": left uncorrected";
    return out;
  }
  const bool have_trajectories = std::all_of(train.begin(), train.end(), [](const SequenceData* q) {
    return !q->odometry.empty() && !q->ground_truth.empty();
  });
  std::vector<Candidate> state(inner.size());
  const JointDrift drift = [&](const std::vector<Candidate>& st) {
    return drift_after(train, rows_of(train, inner, st), kappa);
  };
  const std::vector<double> none = have_trajectories ? drift(state) : std::vector<double>{};
  if (!have_trajectories || relative_gain(none, none).sequences < 2) {
    for (std::size_t k = 0; k < inner.size(); ++k) out[k] = select_by_low_pass(train, inner[k], kappa);
    return out;
  }
  const RelativeGain current = coordinate_ascent(state, none, drift, inner, cv);
  const bool corrects = std::ranges::any_of(state, [](const Candidate& c) { return c.choice != Correction::kNone; });
  const double validated =
      corrects ? largest_effect(train, rows_of(train, inner, state), kappa) : std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < inner.size(); ++k) {
    Selection& s = out[k];
    s.scored_by_drift = true;
    s.choice = state[k].choice;
    s.scale = state[k].choice == Correction::kNone ? 1.0 : state[k].scale;
    s.joint_gain = current.mean, s.joint_t = current.t, s.joint_worst = current.worst;
    s.validated_effect = validated;
    score_alternatives(s, k, state, none, drift, cv);
    s.reason = selection_reason(s, current, cv);
  }
  return out;
}

Selection select_correction(const gp::GpModel& model, const std::vector<const SequenceData*>& train,
                            const std::string& feature, int dof, int kappa, const CvStage& cv) {
  return select_corrections(train, {inner_predictions(model, train, feature, dof, cv)}, kappa, cv).front();
}

}  // namespace debias::pipeline
