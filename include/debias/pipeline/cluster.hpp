#pragma once
// A job on a cluster: its work units handed to a real scheduler (Slurm), and their state.
//
// Units: one per sequence (extract, odometry, errors), one per cv fold (`debias cv --fold`), and
// one finish (cv merge, correct, train, apply, report, diagnose, and map when the job's cluster
// block asks). Each unit writes its own store files, so nothing is copied between nodes; a unit
// complete in the stores is not submitted again.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

struct SubmitOptions {
  bool dry_run = false;   ///< print the scripts and sbatch commands only
  std::string partition;  ///< sbatch --partition ("" = the scheduler's default)
  std::string account;    ///< sbatch --account
  std::string time;       ///< sbatch --time for every unit, overriding the job's cluster block
  /// The job's --set overrides, passed on to every unit so that each sees the same job.
  std::vector<std::string> overrides;
};

/// Writes <output>/slurm/{sequences,folds,finish}.sbatch for the units not complete in the
/// stores, submits them with sbatch (dependencies afterok, --kill-on-invalid-dep=yes) and
/// records the job ids in <output>/slurm/submitted.json. Prints what it does to `out`.
void submit_slurm(const Job& job, const SubmitOptions& options, std::ostream& out);

/// Prints per sequence and stage complete / partial / stale / missing from the stores, the run-level
/// stages, and with `scheduler` the scheduler's state of the jobs recorded in submitted.json.
void print_status(const Job& job, bool scheduler, std::ostream& out);

}  // namespace debias::pipeline
