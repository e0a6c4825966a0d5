// The `debias` command: one subcommand per stage.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "debias/io/error.hpp"
#include "debias/version.hpp"

int main(int argc, char** argv) {
  // Logs go to stderr so that stdout stays for tables and machine-readable output.
  auto logger = spdlog::stderr_color_mt("debias");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"debias: learn and remove the bias of lidar-only odometry"};
  app.set_version_flag("--version", std::string("debias ") + debias::kVersion);
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();

  debias::cli::add_simulate_command(app);
  debias::cli::add_pipeline_commands(app);
  debias::cli::add_evaluate_command(app);
  debias::cli::add_inspect_command(app);
  debias::cli::add_bench_command(app);
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const debias::InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("internal failure: {}", e.what());
    return 1;
  }
  return 0;
}
