#include <stdexcept>

#include "commands.hpp"

namespace debias::cli {

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "inspect (not built yet)");
  cmd->callback([] { throw std::runtime_error("stage 'inspect' is not built yet"); });
}

}  // namespace debias::cli
