#include <stdexcept>

#include "commands.hpp"

namespace debias::cli {

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "simulate (not built yet)");
  cmd->callback([] { throw std::runtime_error("stage 'simulate' is not built yet"); });
}

}  // namespace debias::cli
