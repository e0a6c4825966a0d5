// The stage subcommands: each takes a job file and runs one stage (or, for `run`, all of them).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debias/base/error.hpp"
#include "debias/pipeline/job.hpp"
#include "debias/pipeline/stages.hpp"

namespace debias::cli {
namespace {

struct PipelineArgs {
  std::string job;
  std::vector<std::string> sets;
  bool force = false;
  bool wait = false;
  std::string sequence;
  std::string fold;
  bool merge = false;
  int threads = -1;
  std::string stages;
  std::string model;
  std::vector<std::string> trajectories;
};

pipeline::Job load(const PipelineArgs& a) {
  auto sets = a.sets;
  if (a.threads >= 0) sets.push_back("threads=" + std::to_string(a.threads));
  return pipeline::load_job(a.job, sets);
}

pipeline::StageOptions options(const PipelineArgs& a) {
  pipeline::StageOptions o;
  o.force = a.force;
  o.wait = a.wait;
  if (!a.sequence.empty()) o.sequence = a.sequence;
  if (!a.fold.empty()) o.fold = a.fold;
  o.merge = a.merge;
  if (!a.model.empty()) o.model = a.model;
  return o;
}

// The job keys whose settings enter the stage's hash, with their defaults, from the field tables
// (a default job holds every default). Built only when --help asks.
std::string stage_keys_help(const std::string& stage) {
  std::string keys;
  for (const auto& s : pipeline::job_settings(pipeline::Job{})) {
    if (s.stage != stage && !(stage == "cv" && s.stage == "cv_fit")) continue;
    keys += fmt::format("  {} = {}  [{}] {}\n", s.key, s.value, s.range, s.doc);
  }
  if (keys.empty()) {
    return "\nThis stage has no job keys of its own: it follows the settings of the stages it reads "
           "(`debias config JOB` lists every key).\n";
  }
  return "\nJob keys of this stage (key = default  [range] doc; `debias config JOB` shows a job's values):\n" + keys;
}

CLI::App* add_stage(CLI::App& app, const std::string& name, const std::string& help,
                    const std::shared_ptr<PipelineArgs>& args) {
  auto* cmd = app.add_subcommand(name, help);
  if (name != "run") cmd->footer([name] { return stage_keys_help(name); });
  cmd->add_option("job", args->job, "job file (YAML, see schemas/job.schema.json)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->sets, "override a job value, e.g. --set dataset.root=/data/kitti (repeatable)");
  cmd->add_flag("--force", args->force, "recompute even when the stage's output is complete for this job");
  cmd->add_flag("--wait", args->wait, "wait for another run on the same output folder instead of exiting with 2");
  cmd->add_option("--sequence", args->sequence, "only this sequence (per-sequence stages)");
  cmd->add_option("--threads", args->threads, "threads (overrides the job; 0 = all cores)")->check(CLI::Range(0, 1024));
  return cmd;
}

// The stages a scheduler's fold unit runs for one held-out sequence (--fold).
void add_fold_commands(CLI::App& app) {
  {
    auto args = std::make_shared<PipelineArgs>();
    auto* cmd = add_stage(app, "cv",
                          "leave-one-sequence-out GP cross-validation, (fold, DOF) in parallel -> store/cv.h5; "
                          "folds already computed by --fold are merged without refitting",
                          args);
    auto* fold = cmd->add_option("--fold", args->fold,
                                 "only the fold holding out this sequence (all its DOF) -> store/cv/<seq>.h5");
    cmd->add_flag("--merge", args->merge,
                  "only combine the complete folds of store/cv/ into store/cv.h5; fails if one is missing")
        ->excludes(fold);
    cmd->callback([args] { pipeline::run_job(load(*args), options(*args), {"cv"}); });
  }
  {
    auto args = std::make_shared<PipelineArgs>();
    auto* cmd = add_stage(app, "calibrate",
                          "per-laser errors learned on the training drives at their truth, each held-out drive's "
                          "odometry rerun with them -> store/<seq>/lasers.h5, store/<seq>/calibrated.h5; "
                          "--sequence: that drive's equations only",
                          args);
    cmd->add_option("--fold", args->fold,
                    "only the fold holding out this sequence (or a drive without ground truth's run); every "
                    "training drive's equations must be there");
    cmd->callback([args] { pipeline::run_job(load(*args), options(*args), {"calibrate"}); });
  }
}

}  // namespace

void add_pipeline_commands(CLI::App& app) {
  struct Stage {
    const char* name;
    const char* help;
  };
  const Stage stages[] = {
      {"extract", "keypoints and GP features per frame (TBB over frames) -> store/<seq>/extract.h5"},
      {"odometry",
       "lidar odometry per sequence (sequences in parallel) -> store/<seq>/odometry.h5, poses/odometry/<seq>.txt"},
      {"errors", "kappa-window odometry errors against ground truth -> store/<seq>/errors.h5"},
      {"correct",
       "Algorithm 1 with the cross-validated predictions -> store/<seq>/corrected.h5, poses/corrected/<seq>.txt"},
      {"train", "fit one GP per corrected DOF on every sequence with ground truth -> model.h5"},
      {"report", "KITTI metric before and after correction -> report.md, report.json, plots/"},
      {"diagnose",
       "which DOF carry the error, oracle and constant-bias corrections, what the features explain -> diagnosis.md"},
  };
  for (const auto& s : stages) {
    auto args = std::make_shared<PipelineArgs>();
    auto* cmd = add_stage(app, s.name, s.help, args);
    cmd->callback([args, name = std::string(s.name)] {
      const auto job = load(*args);
      pipeline::run_job(job, options(*args), {name});
    });
  }
  add_fold_commands(app);
  {
    auto args = std::make_shared<PipelineArgs>();
    auto* cmd =
        add_stage(app, "apply", "correct sequences without ground truth with a trained model -> poses/applied/", args);
    cmd->add_option("--model", args->model, "model file (default <output>/model.h5)");
    cmd->callback([args] { pipeline::run_job(load(*args), options(*args), {"apply"}); });
  }
  {
    auto args = std::make_shared<PipelineArgs>();
    auto* cmd =
        add_stage(app, "map", "OctoMap (.bt) of the scans along a trajectory, map entropy, top-down pictures", args);
    cmd->add_option("--trajectory", args->trajectories,
                    "odometry, corrected or gt (repeatable; default: all available)")
        ->check(CLI::IsMember({"odometry", "corrected", "gt"}));
    cmd->callback([args] {
      auto o = options(*args);
      o.trajectories = args->trajectories;
      pipeline::run_job(load(*args), o, {"map"});
    });
  }
  {
    auto args = std::make_shared<PipelineArgs>();
    auto* cmd = add_stage(app, "run", "every stage in order; complete stages are skipped, a killed run resumes", args);
    cmd->add_option("--stages", args->stages, "comma-separated subset, e.g. extract,odometry");
    cmd->callback([args] {
      std::vector<std::string> list;
      std::stringstream ss(args->stages);
      for (std::string s; std::getline(ss, s, ',');)
        if (!s.empty()) list.push_back(s);
      try {
        pipeline::check_stage_names(list);
      } catch (const InputError& e) {
        throw InputError("--stages " + args->stages + ": " + e.what());
      }
      pipeline::run_job(load(*args), options(*args), list);
    });
  }
}

}  // namespace debias::cli
