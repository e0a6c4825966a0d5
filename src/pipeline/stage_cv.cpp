// cv: leave-one-sequence-out cross-validation. For each sequence with ground truth and each
// corrected DOF, fit the GP on the other sequences and predict the held-out one. (fold, DOF)
// pairs run as parallel TBB tasks; the GP's own restarts nest inside.
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <optional>

#include "debias/gp/model.hpp"
#include "debias/gp/model_io.hpp"
#include "debias/io/error.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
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

std::string fit_group(const std::string& fit_key, const std::string& fold, Dof dof) {
  return "fits/" + fit_key + "/" + fold + "/" + to_string(dof);
}

std::optional<gp::GpModel> cached_fit(const Job& job, const std::string& group) {
  const fs::path path = fit_cache_path(job);
  if (!fs::exists(path)) return std::nullopt;
  try {
    if (!io::H5Store(path, io::H5Store::Mode::kRead).exists(group)) return std::nullopt;
    return gp::load_model(path, group);
  } catch (const std::exception& e) {
    spdlog::warn("cv: the fit cache {} is unreadable ({}); refitting", path.string(), e.what());
    return std::nullopt;
  }
}

}  // namespace

void run_cv(const StageContext& ctx) {
  const Job& job = ctx.job;
  const auto gt = ctx.with_ground_truth();
  if (gt.size() < 2)
    throw InputError("cv needs at least two sequences with ground truth, the job has " + std::to_string(gt.size()));
  const fs::path path = cv_store_path(job);
  const std::string hash = job.hash("cv");
  const Inputs inputs = training_inputs(job, gt);
  if (!ctx.options.force && is_current(path, "cv", stage_key(hash, inputs))) {
    spdlog::info("cv: complete for this job, skipped");
    return;
  }
  const std::string fit_key = stage_key(job.hash("cv_fit"), inputs);
  std::vector<SequenceData> data;
  for (const auto& s : gt) {
    data.push_back(load_sequence_data(job, s->name(), true));
    if (job.cv.select_by_inner_cv) attach_trajectories(job, *s, data.back());
  }

  struct Task {
    std::size_t fold;
    Dof dof;
  };
  std::vector<Task> tasks;
  for (std::size_t f = 0; f < data.size(); ++f)
    for (Dof d : job.cv.dofs) tasks.push_back({f, d});
  struct Result {
    Eigen::VectorXd gp_mean, mean, var;
    Selection selection;
    gp::GpModel model;
    bool from_cache = false;
    InnerPredictions inner;
    double seconds = 0;
  };
  std::vector<Result> results(tasks.size());
  std::size_t reused = 0;
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    if (auto m = cached_fit(job, fit_group(fit_key, data[tasks[t].fold].name, tasks[t].dof))) {
      results[t].model = std::move(*m);
      results[t].from_cache = true;
      ++reused;
    }
  }
  if (reused > 0)
    spdlog::info("cv: {} of {} GP fits reused from {}", reused, tasks.size(), fit_cache_path(job).string());
  Progress progress("cv", tasks.size(), "fits");
  tbb::parallel_for(std::size_t{0}, tasks.size(), [&](std::size_t t) {
    const auto t0 = std::chrono::steady_clock::now();
    const Task& task = tasks[t];
    const std::string& feature = job.cv.features.at(task.dof);
    std::vector<const SequenceData*> train;
    for (std::size_t i = 0; i < data.size(); ++i)
      if (i != task.fold) train.push_back(&data[i]);
    Eigen::MatrixXd X, Xs;
    Eigen::VectorXd y, ys;
    stack_training(train, feature, static_cast<int>(task.dof), job.cv.target_clip, X, y);
    stack({&data[task.fold]}, feature, static_cast<int>(task.dof), Xs, ys);
    gp::GpConfig cfg = job.cv.gp;
    cfg.seed = job.cv.gp.seed + 1000 * task.fold + static_cast<std::uint64_t>(task.dof);
    Result& r = results[t];
    if (!r.from_cache) r.model = gp::fit_gp(X, y, cfg);
    r.model.predict(Xs, r.gp_mean, r.var);
    if (job.cv.select_by_inner_cv)
      r.inner = inner_predictions(r.model, train, feature, static_cast<int>(task.dof), job.cv);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.advance();
  });
  // The fold's DOF are chosen together: their corrections interact in the drift they are scored by.
  tbb::parallel_for(std::size_t{0}, data.size(), [&](std::size_t fold) {
    std::vector<std::size_t> of_fold;
    for (std::size_t t = 0; t < tasks.size(); ++t)
      if (tasks[t].fold == fold) of_fold.push_back(t);
    if (job.cv.select_by_inner_cv) {
      std::vector<const SequenceData*> train;
      for (std::size_t i = 0; i < data.size(); ++i)
        if (i != fold) train.push_back(&data[i]);
      std::vector<InnerPredictions> inner;
      for (std::size_t t : of_fold) inner.push_back(results[t].inner);
      const auto chosen = select_corrections(train, inner, job.kappa, job.cv);
      for (std::size_t k = 0; k < of_fold.size(); ++k) results[of_fold[k]].selection = chosen[k];
    }
    for (std::size_t t : of_fold) {
      Result& r = results[t];
      r.mean = corrected_prediction(r.model, r.selection.choice, r.gp_mean, r.selection.scale);
    }
  });
  progress.finish();
  if (reused < tasks.size()) {
    // Written whole under a temporary name and renamed: a killed run leaves the old cache or none,
    // and fits of older keys are dropped.
    io::H5Store cache(fit_cache_path(job), io::H5Store::Mode::kWrite);
    for (std::size_t t = 0; t < tasks.size(); ++t)
      gp::save_model(cache, fit_group(fit_key, data[tasks[t].fold].name, tasks[t].dof), results[t].model);
    cache.commit_file();
  }

  io::H5Store store = begin_stage_file(path, "cv", "cv", hash, inputs);
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const auto& task = tasks[t];
    const auto& r = results[t];
    const std::string g = "cv/" + data[task.fold].name + "/" + to_string(task.dof);
    write_prediction(store, g, r.mean, r.var, r.model, job.cv.features.at(task.dof));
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
                                      {"inner_score_gp", sel.score_gp},
                                      {"inner_score_constant", sel.score_constant},
                                      {"inner_score_none", sel.score_none},
                                      {"inner_t_gp", sel.t_gp},
                                      {"inner_t_constant", sel.t_constant}})
      store.set_attribute(g, name, value);
    store.set_attribute(g, "inner_score",
                        std::string(r.selection.scored_by_drift ? "mean relative t_err gain" : "low-pass residual"));
    const auto& ys = data[task.fold].xi.col(static_cast<int>(task.dof));
    const double rmse_before = std::sqrt(ys.squaredNorm() / static_cast<double>(ys.size()));
    // The GP's own skill, whatever model selection then applied.
    const double rmse_after = std::sqrt((ys - r.gp_mean).squaredNorm() / static_cast<double>(ys.size()));
    store.set_attribute(g, "rmse_uncorrected", rmse_before);
    store.set_attribute(g, "rmse_residual", rmse_after);
    spdlog::info(
        "cv fold {} {}: rmse of xi {:.3e} -> {:.3e} by the GP; inner CV gp x{:.2g} {:.4g} (t {:.2f}, worst {:+.3f}) "
        "constant x{:.2g} {:.4g} (t {:.2f}, worst {:+.3f}) -> {} x{:.2g} ({:.1f} s)",
        data[task.fold].name, to_string(task.dof), rmse_before, rmse_after, r.selection.scale_gp, r.selection.score_gp,
        r.selection.t_gp, r.selection.worst_gp, r.selection.scale_constant, r.selection.score_constant,
        r.selection.t_constant, r.selection.worst_constant, to_string(r.selection.choice), r.selection.scale,
        r.seconds);
  }
  store.set_attribute("cv", "kappa", static_cast<std::int64_t>(job.kappa));
  store.set_attribute("cv", "seconds", progress.seconds());
  store.commit_group("cv");
}

}  // namespace debias::pipeline
