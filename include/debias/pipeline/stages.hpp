#pragma once
// The stages of a job. Each reads what the previous one wrote to the store and writes its own
// group; a stage whose group is complete for the same job hash is skipped unless forced.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "debias/pipeline/dataset.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

struct StageOptions {
  bool force = false;                   ///< recompute even when complete
  bool wait = false;                    ///< wait for another run on the same output instead of failing
  std::optional<std::string> sequence;  ///< only this sequence (where the stage is per sequence)
  std::optional<std::string> fold;      ///< cv: only the fold holding out this sequence -> store/cv/<seq>.h5
  bool merge = false;                   ///< cv: only combine complete folds, fail if one is missing
  std::optional<fs::path> model;        ///< apply: the model file (default <output>/model.h5)
  /// map: which trajectories to map ("odometry", "corrected", "gt"; empty = every one available).
  std::vector<std::string> trajectories;
};

/// What a stage run needs: the job and its opened sequences.
struct StageContext {
  const Job& job;
  std::vector<std::shared_ptr<SequenceSource>> sequences;
  StageOptions options;

  /// The sequences this run works on (all, or the one given by --sequence).
  [[nodiscard]] std::vector<std::shared_ptr<SequenceSource>> selected() const;
  [[nodiscard]] std::vector<std::shared_ptr<SequenceSource>> with_ground_truth() const;
};

/// Names of the stages `run` executes, in order.
const std::vector<std::string>& stage_order();

void run_extract(const StageContext& ctx);
void run_odometry(const StageContext& ctx);
void run_errors(const StageContext& ctx);
void run_cv(const StageContext& ctx);
/// Per-laser calibration from the training drives at their truth; each held-out drive's odometry
/// with it and whether the training drives support applying it -> store/<seq>/calibrated.h5.
void run_calibrate(const StageContext& ctx);
void run_correct(const StageContext& ctx);
void run_train(const StageContext& ctx);
void run_apply(const StageContext& ctx);
void run_report(const StageContext& ctx);
/// Where the error lives (oracle corrections per DOF, constant and slow parts) and what the
/// features explain -> diagnosis.md, diagnosis.json.
void run_diagnose(const StageContext& ctx);
void run_map(const StageContext& ctx);

/// Throws InputError naming the first unknown stage and listing the known ones.
void check_stage_names(const std::vector<std::string>& names);
/// Runs one stage by name inside a task arena of job.threads threads.
void run_stage(const std::string& name, const StageContext& ctx);
/// Runs `stages` (default: stage_order()) in order, after checking, before any work, the stage
/// names, that the output folder can be written, and kappa against the sequence lengths.
void run_job(const Job& job, const StageOptions& options, const std::vector<std::string>& stages = {});

}  // namespace debias::pipeline
