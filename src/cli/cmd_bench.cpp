#include <stdexcept>

#include "commands.hpp"

namespace debias::cli {

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "bench (not built yet)");
  cmd->callback([] { throw std::runtime_error("stage 'bench' is not built yet"); });
}

}  // namespace debias::cli
