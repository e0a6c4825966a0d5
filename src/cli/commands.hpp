#pragma once
// Each `debias` subcommand registers itself on the app. Every add_* function lives in its own
// file src/cli/cmd_<name>.cpp; the callback it installs throws debias::InputError for bad input
// (exit 2) and anything else for internal failures (exit 1).
#include <CLI/CLI.hpp>

namespace debias::cli {

void add_simulate_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_pipeline_commands(CLI::App& app);  // extract, odometry, errors, cv, train, apply, correct, report, map, run
void add_inspect_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_config_commands(CLI::App& app);   // config, schema
void add_cluster_commands(CLI::App& app);  // submit, status

}  // namespace debias::cli
