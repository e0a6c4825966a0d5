#include "unit_status.hpp"

#include "debias/base/error.hpp"
#include "stage_calibrate.hpp"
#include "stage_common.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

// The state of a stage file whose key is `key` ("" when an input is not complete, so the file
// cannot be current).
std::string file_state(const fs::path& file, const std::string& group, const std::string& key) {
  if (!key.empty() && is_current(file, group, key)) return "complete";
  if (fs::exists(file.string() + ".writing")) return "partial";
  return fs::exists(file) ? "stale" : "missing";
}

// The key a stage reading one upstream file would carry now, "" when that file is not complete.
std::string key_after(const Job& job, const std::string& seq, const std::string& stage, const std::string& upstream) {
  const std::string id = identity_or_none(stage_file(job, seq, upstream), upstream);
  if (id == "none") return "";
  Inputs inputs;
  inputs.add(upstream, id);
  return stage_key(job.hash(stage, seq), inputs);
}

}  // namespace

std::string sequence_stage_state(const Job& job, const SequenceSource& seq, const std::string& stage) {
  const std::string& n = seq.name();
  const fs::path file = stage_file(job, n, stage);
  if (stage == kExtract) {
    const std::string key = stage_key(job.hash(kExtract, n), extract_inputs(seq));
    const std::string state = file_state(file, kExtract, key);
    if (state != "complete" && fs::exists(file.parent_path() / "extract.partial" / "meta.h5")) return "partial";
    return state;
  }
  if (stage == kOdometry) {
    if (sequence_stage_state(job, seq, kExtract) != "complete") return file_state(file, kOdometry, "");
    return file_state(file, kOdometry, key_after(job, n, kOdometry, kExtract));
  }
  if (stage == kErrors) {
    if (!seq.has_ground_truth()) return "n/a";
    if (sequence_stage_state(job, seq, kOdometry) != "complete") return file_state(file, kErrors, "");
    return file_state(file, kErrors, key_after(job, n, kErrors, kOdometry));
  }
  throw std::logic_error("sequence_stage_state: not a per-sequence stage: " + stage);
}

bool runs_cv(const StageContext& ctx) { return ctx.with_ground_truth().size() >= 2; }

std::string run_stage_state(const StageContext& ctx, const std::string& stage) {
  const Job& job = ctx.job;
  try {
    if (stage == "cv") {
      if (!runs_cv(ctx)) return "n/a";
      const std::string key = stage_key(job.hash("cv"), training_inputs(job, ctx.with_ground_truth()));
      return file_state(cv_store_path(job), "cv", key);
    }
    if (stage == "report")
      return report_is_current(ctx) ? "complete" : fs::exists(record_path(job, stage)) ? "stale" : "missing";
    if (stage == "diagnose") {
      if (!runs_cv(ctx)) return "n/a";
      return diagnose_is_current(ctx) ? "complete" : fs::exists(record_path(job, stage)) ? "stale" : "missing";
    }
  } catch (const InputError&) {
    // An input stage is not complete: what is there is of older inputs.
    return fs::exists(stage == "cv" ? cv_store_path(job) : record_path(job, stage)) ? "stale" : "missing";
  }
  throw std::logic_error("run_stage_state: not a run-level stage: " + stage);
}

UnitStates unit_states(const StageContext& ctx) {
  UnitStates u;
  bool all = true;
  for (const auto& s : ctx.sequences) {
    bool complete = true;
    for (const auto& stage : {kExtract, kOdometry, kErrors}) {
      const std::string state = sequence_stage_state(ctx.job, *s, stage);
      complete = complete && (state == "complete" || state == "n/a");
    }
    complete = complete && calibrate_equations_done(ctx.job, *s);
    u.sequences.push_back(s->name());
    u.sequence_complete.push_back(complete);
    all = all && complete;
  }
  if (runs_cv(ctx)) {
    for (const auto& s : ctx.with_ground_truth()) {
      u.folds.push_back(s->name());
      // A fold merged into a current cv.h5 is done even if its own file went away.
      const bool cv = fold_state(ctx, s->name()) == "complete" || run_stage_state(ctx, "cv") == "complete";
      const std::string calibrate = calibrate_fold_state(ctx, *s);
      u.fold_complete.push_back(cv && (calibrate == "complete" || calibrate == "n/a"));
    }
  }
  u.finish_complete = all && run_stage_state(ctx, "report") == "complete" &&
                      (!runs_cv(ctx) || run_stage_state(ctx, "diagnose") == "complete") &&
                      (!ctx.job.cluster.map || fs::exists(ctx.job.output / "maps" / "map_quality.json"));
  return u;
}

}  // namespace debias::pipeline
