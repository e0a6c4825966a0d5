#include <spdlog/spdlog.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <functional>
#include <map>

#include "debias/io/error.hpp"
#include "debias/pipeline/stages.hpp"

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
  static const std::vector<std::string> order = {"extract", "odometry", "errors", "cv",      "correct",
                                                 "train",   "apply",    "report", "diagnose"};
  return order;
}

void run_stage(const std::string& name, const StageContext& ctx) {
  static const std::map<std::string, std::function<void(const StageContext&)>> stages = {
      {"extract", run_extract}, {"odometry", run_odometry}, {"errors", run_errors},
      {"cv", run_cv},           {"correct", run_correct},   {"train", run_train},
      {"apply", run_apply},     {"report", run_report},     {"diagnose", run_diagnose},
      {"map", run_map}};
  const auto it = stages.find(name);
  if (it == stages.end()) throw InputError("unknown stage '" + name + "'");
  // An arena, not a global limit: the job's thread count applies to this run only.
  const int threads = ctx.job.threads > 0 ? ctx.job.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  const auto t0 = std::chrono::steady_clock::now();
  spdlog::info("stage {} ({} threads)", name, threads);
  arena.execute([&] { it->second(ctx); });
  spdlog::info("stage {} done in {:.1f} s", name,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void run_job(const Job& job, const StageOptions& options, const std::vector<std::string>& stages) {
  StageContext ctx{job, open_sequences(job), options};
  const bool any_test =
      std::any_of(ctx.sequences.begin(), ctx.sequences.end(), [](const auto& s) { return !s->has_ground_truth(); });
  for (const auto& name : stages.empty() ? stage_order() : stages) {
    if (stages.empty() && (name == "train" || name == "apply") && !any_test) continue;  // nothing to apply to
    if (stages.empty() && (name == "cv" || name == "correct" || name == "diagnose") &&
        ctx.with_ground_truth().size() < 2)
      continue;
    run_stage(name, ctx);
  }
}

}  // namespace debias::pipeline
