// debias submit / status: a job's work units on a scheduler (Slurm), and their state.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debias/pipeline/cluster.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::cli {
namespace {

struct ClusterArgs {
  std::string job;
  std::vector<std::string> sets;
  std::string engine = "slurm";
  pipeline::SubmitOptions submit;
};

CLI::App* add_job_command(CLI::App& app, const std::string& name, const std::string& help,
                          const std::shared_ptr<ClusterArgs>& args) {
  auto* cmd = app.add_subcommand(name, help);
  cmd->add_option("job", args->job, "job file (YAML, see schemas/job.schema.json)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->sets, "override a job value (repeatable); submit passes it on to every unit");
  return cmd;
}

}  // namespace

void add_cluster_commands(CLI::App& app) {
  {
    auto args = std::make_shared<ClusterArgs>();
    auto* cmd = add_job_command(app, "submit",
                                "submit the job's incomplete work units to a scheduler: an array of sequences "
                                "(extract, odometry, errors, the calibrate stage's equations), an array of folds "
                                "(cv, calibrate), then one finish unit",
                                args);
    cmd->add_option("--engine", args->engine, "scheduler")->check(CLI::IsMember({"slurm"}))->capture_default_str();
    cmd->add_flag("--dry-run", args->submit.dry_run, "print the sbatch scripts and commands, submit nothing");
    cmd->add_option("--partition", args->submit.partition, "sbatch --partition");
    cmd->add_option("--account", args->submit.account, "sbatch --account");
    cmd->add_option("--time", args->submit.time,
                    "sbatch --time of every unit (default: the job's cluster.<unit>.time_minutes)");
    cmd->callback([args] {
      args->submit.overrides = args->sets;
      pipeline::submit_slurm(pipeline::load_job(args->job, args->sets), args->submit, std::cout);
    });
  }
  {
    auto args = std::make_shared<ClusterArgs>();
    auto* cmd = add_job_command(
        app, "status",
        "per sequence and stage complete / partial / stale / missing, from the stores; with --engine also the "
        "scheduler's state of the submitted units",
        args);
    auto* engine =
        cmd->add_option("--engine", args->engine, "also ask this scheduler")->check(CLI::IsMember({"slurm"}));
    cmd->callback([args, engine] {
      pipeline::print_status(pipeline::load_job(args->job, args->sets), engine->count() > 0, std::cout);
    });
  }
}

}  // namespace debias::cli
