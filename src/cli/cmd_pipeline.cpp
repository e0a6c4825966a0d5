#include <stdexcept>
#include <string>

#include "commands.hpp"

namespace debias::cli {

void add_pipeline_commands(CLI::App& app) {
  for (const char* name : {"extract", "odometry", "errors", "cv", "train", "apply", "correct", "report", "map", "run"}) {
    auto* cmd = app.add_subcommand(name, std::string(name) + " (not built yet)");
    cmd->callback([n = std::string(name)] { throw std::runtime_error("stage '" + n + "' is not built yet"); });
  }
}

}  // namespace debias::cli
