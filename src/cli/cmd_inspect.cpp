#include <iostream>

#include "commands.hpp"
#include "debias/io/store.hpp"

namespace debias::cli {

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect",
                                 "summarise an HDF5 store file: groups, datasets with shape, type, filters and units "
                                 "(a group of many per-frame datasets in one line); store/<seq>.h5 shows every stage "
                                 "of a sequence");
  auto file = std::make_shared<std::string>();
  auto options = std::make_shared<io::DescribeOptions>();
  cmd->add_option("file", *file, "an .h5 file written by debias")->required();
  cmd->add_option("group", options->group, "only this group, e.g. /extract/features (default: the whole file)");
  cmd->add_flag("--all", options->all, "every group, dataset and attribute, each per-frame dataset on its own line");
  cmd->callback([file, options] { std::cout << io::describe_store(*file, *options); });
}

}  // namespace debias::cli
