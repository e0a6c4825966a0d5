// cv: leave-one-sequence-out cross-validation. For each sequence with ground truth and each
// corrected DOF, fit the GP on the other sequences and predict the held-out one. (fold, DOF)
// pairs run as parallel TBB tasks; the GP's own restarts nest inside. A fold can also run as its
// own unit (`cv --fold SEQ` -> store/cv/<seq>.h5); the plain stage then copies it into cv.h5.
// Both write a fold through write_fold(), and a fold's seeds depend only on its index in the
// job's sequences with ground truth, so the two give the same bits.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "debias/base/error.hpp"
#include "debias/gp/model.hpp"
#include "debias/gp/model_io.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
#include "debias/pipeline/stop.hpp"
#include "digest.hpp"
#include "model_selection.hpp"
#include "stage_common.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"
#include "training_data.hpp"

namespace debias::pipeline {
namespace {

/// The GP fits of the cv stage, kept beside the stores so that a rerun which changes only the
/// model selection (or the gate) reuses them: the fits are the stage's cost, the selection takes
/// seconds. Groups are keyed by everything a fit depends on (`fit_key`: Job::hash("cv_fit") and
/// the stage's inputs; then fold, DOF).
fs::path fit_cache_path(const Job& job) { return job.store_dir() / "cv_fits.h5"; }

/// store/cv/<seq>.h5: one fold computed as its own unit (`debias cv --fold SEQ`), with its fits.
fs::path fold_path(const Job& job, const std::string& seq) { return job.store_dir() / "cv" / (seq + ".h5"); }
const std::string kCvFold = "cv_fold";

std::string fit_group(const std::string& fit_key, const std::string& fold, Dof dof) {
  return "fits/" + fit_key + "/" + fold + "/" + to_string(dof);
}

std::optional<gp::GpModel> cached_fit(const fs::path& path, const std::string& group) {
  if (!fs::exists(path)) return std::nullopt;
  try {
    if (!io::H5Store(path, io::H5Store::Mode::kRead).exists(group)) return std::nullopt;
    return gp::load_model(path, group);
  } catch (const std::exception& e) {
    spdlog::warn("cv: the fit cache {} is unreadable ({}); refitting", path.string(), e.what());
    return std::nullopt;
  }
}

// One (fold, DOF) of the cross-validation.
struct DofResult {
  Eigen::VectorXd gp_mean, constant, mean, var;
  Selection selection;
  gp::GpModel model;
  bool from_cache = false;
  InnerPredictions inner;
  double seconds = 0;
};

/// What every fold reads: the sequences with ground truth, in job order (the fold index seeds
/// the fits, so a fold computed alone gives what it gives among all).
struct CvData {
  std::vector<std::shared_ptr<SequenceSource>> gt;
  Inputs inputs;
  std::string fit_key;
  std::vector<SequenceData> data;
};

CvData cv_inputs(const StageContext& ctx) {
  CvData d;
  d.gt = ctx.with_ground_truth();
  if (d.gt.size() < 2)
    throw InputError("cv needs at least two sequences with ground truth, the job has " + std::to_string(d.gt.size()));
  d.inputs = training_inputs(ctx.job, d.gt);
  d.fit_key = stage_key(ctx.job.hash("cv_fit"), d.inputs);
  return d;
}

void load_cv_data(const Job& job, CvData& d) {
  for (const auto& s : d.gt) {
    d.data.push_back(load_sequence_data(job, s->name(), true));
    if (job.cv.select_by_inner_cv) attach_trajectories(*s, d.data.back());
  }
}

std::size_t fold_index(const CvData& d, const std::string& seq) {
  for (std::size_t i = 0; i < d.gt.size(); ++i)
    if (d.gt[i]->name() == seq) return i;
  std::string names;
  for (const auto& s : d.gt) names += (names.empty() ? "" : ", ") + s->name();
  throw InputError("--fold " + seq + ": not a sequence with ground truth of this job (the folds: " + names + ")");
}

/// The settings hash of one fold's file: the cv stage's and the held-out sequence.
std::string fold_hash(const Job& job, const std::string& seq) { return digest(job.hash("cv") + "|fold=" + seq); }

/// Scales the held-out sequence's correction back to the largest effect the inner CV validated
/// (validated_effect_factor), measured before the variance gate like the inner effects.
void limit_to_validated_effect(const Job& job, const SequenceData& held_out, std::vector<DofResult>& of_fold) {
  // Nothing corrected (no effect was validated) or the limit off: there is nothing to measure.
  if (job.cv.selection_effect_limit <= 0 || !std::isfinite(of_fold.front().selection.validated_effect)) return;
  std::vector<Eigen::VectorXd> means;
  for (const auto& r : of_fold) means.push_back(r.mean);
  const auto rows =
      assemble_xi_star(static_cast<std::size_t>(held_out.window_length.size()), job.cv.dofs, means, means, 0.0);
  const double effect = correction_effect(held_out, rows, job.kappa);
  const double factor =
      validated_effect_factor(effect, of_fold.front().selection.validated_effect, job.cv.selection_effect_limit);
  for (auto& r : of_fold) {
    r.selection.target_effect = effect;
    if (factor >= 1.0 || r.selection.choice == Correction::kNone) continue;
    r.mean *= factor;
    r.selection.scale *= factor;
    r.selection.reason += fmt::format(
        "; scaled by a further {:.3g}: it would move this sequence by {:.3g} %, the inner CV saw it move one by at "
        "most {:.3g} %",
        factor, effect, r.selection.validated_effect);
  }
}

/// Fits, predicts and selects the corrections of `folds`; one vector of DOF results per fold.
/// (fold, DOF) pairs run in parallel, then each fold's DOF are chosen together.
std::vector<std::vector<DofResult>> compute_folds(const Job& job, const CvData& d,
                                                  const std::vector<std::size_t>& folds) {
  struct Task {
    std::size_t slot, fold;
    std::size_t k;
    Dof dof;
  };
  std::vector<Task> tasks;
  for (std::size_t s = 0; s < folds.size(); ++s)
    for (std::size_t k = 0; k < job.cv.dofs.size(); ++k) tasks.push_back({s, folds[s], k, job.cv.dofs[k]});
  std::vector<std::vector<DofResult>> results(folds.size(), std::vector<DofResult>(job.cv.dofs.size()));
  std::size_t reused = 0;
  for (const auto& task : tasks) {
    const std::string& seq = d.data[task.fold].name;
    const std::string group = fit_group(d.fit_key, seq, task.dof);
    auto m = cached_fit(fold_path(job, seq), group);
    if (!m) m = cached_fit(fit_cache_path(job), group);
    if (m) {
      results[task.slot][task.k].model = std::move(*m);
      results[task.slot][task.k].from_cache = true;
      ++reused;
    }
  }
  if (reused > 0) spdlog::info("cv: {} of {} GP fits reused from earlier runs", reused, tasks.size());
  Progress progress("cv", tasks.size(), "fits");
  tbb::parallel_for(std::size_t{0}, tasks.size(), [&](std::size_t t) {
    const auto t0 = std::chrono::steady_clock::now();
    const Task& task = tasks[t];
    const std::string& feature = job.cv.features.at(task.dof);
    std::vector<const SequenceData*> train;
    for (std::size_t i = 0; i < d.data.size(); ++i)
      if (i != task.fold) train.push_back(&d.data[i]);
    Eigen::MatrixXd X, Xs;
    Eigen::VectorXd y, ys;
    stack_training(train, feature, static_cast<int>(task.dof), job.cv.target_clip, X, y);
    stack({&d.data[task.fold]}, feature, static_cast<int>(task.dof), Xs, ys);
    gp::GpConfig cfg = job.cv.gp;
    cfg.seed = job.cv.gp.seed + 1000 * task.fold + static_cast<std::uint64_t>(task.dof);
    DofResult& r = results[task.slot][task.k];
    if (!r.from_cache) {
      stop_point("cv fold " + d.data[task.fold].name + " " + to_string(task.dof));
      r.model = gp::fit_gp(X, y, cfg);
    }
    r.model.predict(Xs, r.gp_mean, r.var);
    r.constant = constant_prediction(constant_level(y, train, job.cv.constant), job.cv.constant, d.data[task.fold]);
    if (job.cv.select_by_inner_cv)
      r.inner = inner_predictions(r.model, train, feature, static_cast<int>(task.dof), job.cv);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.advance();
  });
  // The fold's DOF are chosen together: their corrections interact in the drift they are scored by.
  tbb::parallel_for(std::size_t{0}, folds.size(), [&](std::size_t s) {
    const std::size_t fold = folds[s];
    auto& of_fold = results[s];
    if (job.cv.select_by_inner_cv) {
      std::vector<const SequenceData*> train;
      for (std::size_t i = 0; i < d.data.size(); ++i)
        if (i != fold) train.push_back(&d.data[i]);
      std::vector<InnerPredictions> inner;
      for (const auto& r : of_fold) inner.push_back(r.inner);
      const auto chosen = select_corrections(train, inner, job.kappa, job.cv);
      for (std::size_t k = 0; k < of_fold.size(); ++k) of_fold[k].selection = chosen[k];
    }
    for (auto& r : of_fold) r.mean = corrected_prediction(r.constant, r.selection.choice, r.gp_mean, r.selection.scale);
    if (job.cv.select_by_inner_cv) limit_to_validated_effect(job, d.data[fold], of_fold);
  });
  progress.finish();
  return results;
}

/// Writes one fold's DOF under `prefix`/<dof>: the layout of /cv/<seq> in cv.h5.
void write_fold(io::H5Store& store, const std::string& prefix, const Job& job, const SequenceData& held_out,
                const std::vector<DofResult>& results) {
  for (std::size_t k = 0; k < job.cv.dofs.size(); ++k) {
    const Dof dof = job.cv.dofs[k];
    const auto& r = results[k];
    const std::string g = prefix + "/" + to_string(dof);
    write_prediction(store, g, r.mean, r.var, r.model, job.cv.features.at(dof));
    store.set_attribute(g, "seconds", r.seconds);
    store.write(g + "/gp_mean", std::vector<double>(r.gp_mean.data(), r.gp_mean.data() + r.gp_mean.size()),
                {"m or rad", "velodyne", "the GP's predicted xi_err before model selection"});
    store.set_attribute(g, "correction", to_string(r.selection.choice));
    store.set_attribute(g, "correction_scale", r.selection.scale);
    store.set_attribute(
        g, "correction_reason",
        r.selection.reason.empty() ? std::string("stages.cv.selection: always_gp") : r.selection.reason);
    const Selection& sel = r.selection;
    for (const auto& [name, value] : {std::pair{"inner_worst_gp", sel.worst_gp},
                                      {"inner_worst_constant", sel.worst_constant},
                                      {"inner_scale_gp", sel.scale_gp},
                                      {"inner_scale_constant", sel.scale_constant},
                                      {"inner_joint_gain", sel.joint_gain},
                                      {"inner_joint_t", sel.joint_t},
                                      {"inner_joint_worst", sel.joint_worst},
                                      {"inner_validated_effect", sel.validated_effect},
                                      {"target_effect", sel.target_effect},
                                      {"inner_score_gp", sel.score_gp},
                                      {"inner_score_constant", sel.score_constant},
                                      {"inner_score_none", sel.score_none},
                                      {"inner_t_gp", sel.t_gp},
                                      {"inner_t_constant", sel.t_constant}})
      store.set_attribute(g, name, value);
    store.set_attribute(g, "inner_score",
                        std::string(r.selection.scored_by_drift ? "mean relative t_err gain" : "low-pass residual"));
    const auto& ys = held_out.xi.col(static_cast<int>(dof));
    const double rmse_before = std::sqrt(ys.squaredNorm() / static_cast<double>(ys.size()));
    // The GP's own skill, whatever model selection then applied.
    const double rmse_after = std::sqrt((ys - r.gp_mean).squaredNorm() / static_cast<double>(ys.size()));
    store.set_attribute(g, "rmse_uncorrected", rmse_before);
    store.set_attribute(g, "rmse_residual", rmse_after);
    spdlog::info(
        "cv fold {} {}: rmse of xi {:.3e} -> {:.3e} by the GP; inner CV gp x{:.2g} {:.4g} (t {:.2f}, worst {:+.3f}) "
        "constant x{:.2g} {:.4g} (t {:.2f}, worst {:+.3f}) -> {} x{:.2g} ({:.1f} s)",
        held_out.name, to_string(dof), rmse_before, rmse_after, r.selection.scale_gp, r.selection.score_gp,
        r.selection.t_gp, r.selection.worst_gp, r.selection.scale_constant, r.selection.score_constant,
        r.selection.t_constant, r.selection.worst_constant, to_string(r.selection.choice), r.selection.scale,
        r.seconds);
  }
}

void save_fits(io::H5Store& store, const Job& job, const CvData& d, std::size_t fold,
               const std::vector<DofResult>& results) {
  for (std::size_t k = 0; k < job.cv.dofs.size(); ++k)
    gp::save_model(store, fit_group(d.fit_key, d.data[fold].name, job.cv.dofs[k]), results[k].model);
}

// One held-out sequence into store/cv/<seq>.h5, for a scheduler running the folds as separate
// units; the plain cv stage (or --merge) then copies it into cv.h5 without refitting.
void run_cv_fold(const StageContext& ctx, const std::string& seq) {
  const Job& job = ctx.job;
  CvData d = cv_inputs(ctx);
  const std::size_t fold = fold_index(d, seq);
  const fs::path path = fold_path(job, seq);
  const std::string hash = fold_hash(job, seq);
  if (!ctx.options.force && is_current(path, kCvFold, stage_key(hash, d.inputs))) {
    spdlog::info("cv fold {}: complete for this job, skipped", seq);
    return;
  }
  load_cv_data(job, d);
  const auto results = compute_folds(job, d, {fold});
  fs::create_directories(path.parent_path());
  io::H5Store store = begin_stage_file(path, kCvFold, "cv", hash, d.inputs);
  write_fold(store, kCvFold, job, d.data[fold], results[0]);
  save_fits(store, job, d, fold, results[0]);
  store.set_attribute(kCvFold, "fold", seq);
  store.commit_group(kCvFold);
}

}  // namespace

std::string fold_state(const StageContext& ctx, const std::string& seq) {
  const fs::path path = fold_path(ctx.job, seq);
  if (!fs::exists(path)) return fs::exists(path.string() + ".writing") ? "partial" : "missing";
  try {
    const CvData d = cv_inputs(ctx);
    if (is_current(path, kCvFold, stage_key(fold_hash(ctx.job, seq), d.inputs))) return "complete";
  } catch (const InputError&) {
    // An input stage not complete: the fold file is of older inputs.
  }
  return "stale";
}

void run_cv(const StageContext& ctx) {
  const Job& job = ctx.job;
  if (ctx.options.fold) return run_cv_fold(ctx, *ctx.options.fold);
  CvData d = cv_inputs(ctx);
  const fs::path path = cv_store_path(job);
  const std::string hash = job.hash("cv");
  if (!ctx.options.force && is_current(path, "cv", stage_key(hash, d.inputs))) {
    spdlog::info("cv: complete for this job, skipped");
    return;
  }
  // Folds a scheduler already computed are copied, the others computed here.
  std::vector<std::size_t> todo;
  std::vector<bool> from_file(d.gt.size(), false);
  for (std::size_t f = 0; f < d.gt.size(); ++f) {
    const std::string& seq = d.gt[f]->name();
    // --force recomputes the folds, except with --merge, which only ever copies them.
    from_file[f] = (ctx.options.merge || !ctx.options.force) &&
                   is_current(fold_path(job, seq), kCvFold, stage_key(fold_hash(job, seq), d.inputs));
    if (!from_file[f]) todo.push_back(f);
  }
  if (ctx.options.merge && !todo.empty()) {
    std::string missing;
    for (std::size_t f : todo) missing += (missing.empty() ? "" : ", ") + d.gt[f]->name();
    throw InputError("cv --merge: no complete fold for this job of " + missing + " (" +
                     fold_path(job, d.gt[todo.front()]->name()).string() + " ...); run `debias cv " +
                     job.source.string() + " --fold SEQ` for each");
  }
  if (todo.size() < d.gt.size())
    spdlog::info("cv: {} of {} folds from {}", d.gt.size() - todo.size(), d.gt.size(),
                 fold_path(job, d.gt.front()->name()).parent_path().string());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<DofResult>> computed;
  if (!todo.empty()) {
    load_cv_data(job, d);
    computed = compute_folds(job, d, todo);
    bool all_cached = true;
    for (const auto& fold : computed)
      for (const auto& r : fold) all_cached = all_cached && r.from_cache;
    if (!all_cached) {
      // Written whole under a temporary name and renamed: a killed run leaves the old cache or
      // none, and fits of older keys are dropped.
      io::H5Store cache(fit_cache_path(job), io::H5Store::Mode::kWrite);
      for (std::size_t s = 0; s < todo.size(); ++s) save_fits(cache, job, d, todo[s], computed[s]);
      cache.commit_file();
    }
  }

  io::H5Store store = begin_stage_file(path, "cv", "cv", hash, d.inputs);
  std::size_t slot = 0;
  for (std::size_t f = 0; f < d.gt.size(); ++f) {
    const std::string prefix = "cv/" + d.gt[f]->name();
    if (from_file[f]) {
      const io::H5Store fold(fold_path(job, d.gt[f]->name()), io::H5Store::Mode::kRead);
      for (Dof dof : job.cv.dofs) store.copy_from(fold, kCvFold + "/" + to_string(dof), prefix + "/" + to_string(dof));
    } else {
      write_fold(store, prefix, job, d.data[f], computed[slot++]);
    }
  }
  store.set_attribute("cv", "kappa", static_cast<std::int64_t>(job.kappa));
  store.set_attribute("cv", "seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  store.commit_group("cv");
}

}  // namespace debias::pipeline
