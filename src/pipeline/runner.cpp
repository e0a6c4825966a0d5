#include <spdlog/spdlog.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>

#include "debias/base/error.hpp"
#include "debias/pipeline/stages.hpp"
#include "debias/pipeline/stop.hpp"
#include "output_lock.hpp"
#include "stage_files.hpp"

namespace debias::pipeline {

std::vector<std::shared_ptr<SequenceSource>> StageContext::selected() const {
  if (!options.sequence) return sequences;
  for (const auto& s : sequences)
    if (s->name() == *options.sequence) return {s};
  throw InputError("--sequence " + *options.sequence + ": the job has no such sequence");
}

std::vector<std::shared_ptr<SequenceSource>> StageContext::with_ground_truth() const {
  std::vector<std::shared_ptr<SequenceSource>> out;
  for (const auto& s : sequences)
    if (s->has_ground_truth()) out.push_back(s);
  return out;
}

const std::vector<std::string>& stage_order() {
  static const std::vector<std::string> order = {"extract", "odometry", "errors", "calibrate", "cv",
                                                 "correct", "train",    "apply",  "report",    "diagnose"};
  return order;
}

namespace {

const std::map<std::string, std::function<void(const StageContext&)>>& stage_table() {
  static const std::map<std::string, std::function<void(const StageContext&)>> stages = {
      {"extract", run_extract},     {"odometry", run_odometry}, {"errors", run_errors}, {"cv", run_cv},
      {"calibrate", run_calibrate}, {"correct", run_correct},   {"train", run_train},   {"apply", run_apply},
      {"report", run_report},       {"diagnose", run_diagnose}, {"map", run_map}};
  return stages;
}

// Checked before any work: a folder under a regular file or on a read-only mount would
// otherwise fail only when the first stage writes, after minutes of computing.
void prepare_output(const Job& job) {
  const std::string where = "output folder '" + job.output.string() + "' (job " + job.source.string() + ")";
  std::error_code ec;
  fs::create_directories(job.output, ec);
  if (ec) throw InputError(where + " cannot be created: " + ec.message());
  if (!fs::is_directory(job.output)) throw InputError(where + " is not a folder");
  const fs::path probe = job.output / (".write-test-" + std::to_string(::getpid()));
  errno = 0;
  const bool writable = static_cast<bool>(std::ofstream(probe));
  const int err = errno;
  fs::remove(probe, ec);
  if (!writable) throw InputError(where + " is not writable: " + std::strerror(err));
}

// kappa-window errors need more frames than kappa in every sequence with ground truth.
void check_kappa(const StageContext& ctx) {
  for (const auto& s : ctx.selected()) {
    if (!s->has_ground_truth() || s->size() > static_cast<std::size_t>(ctx.job.kappa)) continue;
    throw InputError("sequence " + s->name() + " has " + std::to_string(s->size()) +
                     " frames, too few for kappa = " + std::to_string(ctx.job.kappa) + " (job " +
                     ctx.job.source.string() + "): kappa must be below every sequence's frame count");
  }
}

// The lock of a unit run (one sequence's per-sequence stages, one cv fold), "" for the folder.
std::string lock_unit(const StageOptions& options, const std::vector<std::string>& stages) {
  if (options.fold && (stages == std::vector<std::string>{"cv"} || stages == std::vector<std::string>{"calibrate"}))
    return "fold-" + *options.fold;
  if (!options.sequence || stages.empty()) return "";
  for (const auto& s : stages)
    if (s != "extract" && s != "odometry" && s != "errors" && s != "calibrate") return "";  // calibrate: S's equations
  return "sequence-" + *options.sequence;
}

}  // namespace

void check_stage_names(const std::vector<std::string>& names) {
  for (const auto& name : names) {
    if (stage_table().count(name)) continue;
    std::string known;
    for (const auto& s : stage_order()) known += (known.empty() ? "" : ", ") + s;
    throw InputError("unknown stage '" + name + "' (the stages: " + known + ", map)");
  }
}

void run_stage(const std::string& name, const StageContext& ctx) {
  check_stage_names({name});
  const auto it = stage_table().find(name);
  // An arena, not a global limit: the job's thread count applies to this run only.
  const int threads = ctx.job.threads > 0 ? ctx.job.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  const auto t0 = std::chrono::steady_clock::now();
  spdlog::info("stage {} ({} threads)", name, threads);
  stop_point("the start of stage " + name);
  arena.execute([&] { it->second(ctx); });
  spdlog::info("stage {} done in {:.1f} s", name,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void run_job(const Job& job, const StageOptions& options, const std::vector<std::string>& stages) {
  check_stage_names(stages);
  if (options.fold && stages != std::vector<std::string>{"cv"} && stages != std::vector<std::string>{"calibrate"})
    throw InputError("--fold is an option of the cv and calibrate stages");
  prepare_output(job);
  // A unit (one sequence's per-sequence stages, one cv fold) writes only its own files, so units
  // of one output run side by side, as a scheduler starts them.
  const OutputLock lock(job.output, options.wait, lock_unit(options, stages));
  StageContext ctx{job, open_sequences(job), options};
  std::vector<std::string> names;
  for (const auto& s : ctx.sequences) names.push_back(s->name());
  check_store_layout(job, names);
  if (stages.empty() || std::find(stages.begin(), stages.end(), "errors") != stages.end()) check_kappa(ctx);
  const bool any_test =
      std::any_of(ctx.sequences.begin(), ctx.sequences.end(), [](const auto& s) { return !s->has_ground_truth(); });
  for (const auto& name : stages.empty() ? stage_order() : stages) {
    if (stages.empty() && (name == "train" || name == "apply") && !any_test) continue;  // nothing to apply to
    if (stages.empty() && (name == "cv" || name == "calibrate" || name == "correct" || name == "diagnose") &&
        ctx.with_ground_truth().size() < 2)
      continue;
    run_stage(name, ctx);
  }
}

}  // namespace debias::pipeline
