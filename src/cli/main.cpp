// The `debias` command: one subcommand per stage.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "debias/base/error.hpp"
#include "debias/io/hdf5_exit.hpp"
#include "debias/pipeline/stop.hpp"
#include "debias/version.hpp"

namespace {

int run(int argc, char** argv);

// HDF5's clean-up at exit would crash on an abandoned file (hdf5_exit.hpp): skip it then.
int leave(int code) {
  if (!debias::io::hdf5_file_abandoned()) return code;
  spdlog::shutdown();
  std::cout.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

}  // namespace

int main(int argc, char** argv) { return leave(run(argc, argv)); }

namespace {

int run(int argc, char** argv) {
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
  debias::cli::add_config_commands(app);
  debias::cli::add_cluster_commands(app);
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });
  debias::pipeline::install_stop_handlers();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const debias::InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const debias::pipeline::StopRequested& e) {
    spdlog::error("{}", e.what());
    return debias::pipeline::stop_exit_code(e);
  } catch (const std::filesystem::filesystem_error& e) {
    // A path that cannot be made or written (read-only, not a folder, disk full): the
    // environment, not a bug.
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("internal failure: {}", e.what());
    return 1;
  } catch (...) {
    // Not a std::exception (an HDF5 or TBB type that escaped its wrapper): still a message
    // and exit code 1, not std::terminate.
    spdlog::error("internal failure: an exception of unknown type; please report it with the command that gave it");
    return 1;
  }
  return 0;
}

}  // namespace
