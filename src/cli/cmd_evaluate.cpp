#include <stdexcept>

#include "commands.hpp"

namespace debias::cli {

void add_evaluate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("evaluate", "evaluate (not built yet)");
  cmd->callback([] { throw std::runtime_error("stage 'evaluate' is not built yet"); });
}

}  // namespace debias::cli
