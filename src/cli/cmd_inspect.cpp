#include <iostream>

#include "commands.hpp"
#include "debias/io/store.hpp"

namespace debias::cli {

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect",
                                 "print the groups, datasets (shape) and attributes of an HDF5 store file; "
                                 "store/<seq>.h5 shows every stage of a sequence");
  auto file = std::make_shared<std::string>();
  cmd->add_option("file", *file, "an .h5 file written by debias")->required();
  cmd->callback([file] { std::cout << io::describe_store(*file); });
}

}  // namespace debias::cli
