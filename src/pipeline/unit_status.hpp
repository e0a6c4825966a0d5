#pragma once
// What the stores say about each stage and work unit, without running anything: the states
// `debias status` prints and from which `debias submit` decides what to (re)submit. A stage is
//   complete  its file carries the key computed now (it would be skipped),
//   partial   an interrupted write is there to resume or replace (extract.partial/, <file>.writing),
//   stale     its file is of other settings or inputs (it would be recomputed),
//   missing   nothing of it,
//   n/a       it does not apply (errors of a sequence without ground truth).
#include <string>
#include <vector>

#include "debias/pipeline/stages.hpp"

namespace debias::pipeline {

/// extract, odometry or errors of one sequence.
std::string sequence_stage_state(const Job& job, const SequenceSource& seq, const std::string& stage);

/// The run-level stages: cv, report, diagnose.
std::string run_stage_state(const StageContext& ctx, const std::string& stage);

/// The work units a scheduler runs, each complete or not.
struct UnitStates {
  std::vector<std::string> sequences;  ///< every sequence of the job, in order
  std::vector<bool> sequence_complete;
  std::vector<std::string> folds;  ///< the sequences with ground truth (when the job runs cv)
  std::vector<bool> fold_complete;
  bool finish_complete = false;
};
UnitStates unit_states(const StageContext& ctx);

/// True when the job runs the cross-validation (two sequences with ground truth or more).
bool runs_cv(const StageContext& ctx);

}  // namespace debias::pipeline
