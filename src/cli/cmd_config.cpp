// `debias config JOB`: the resolved job, every key with its value, default, range and doc;
// `debias schema`: the job file's JSON schema. Both come from the loader's field tables.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::cli {
namespace {

struct ConfigArgs {
  std::string job;
  std::vector<std::string> sets;
  bool changed_only = false;
};

void print_settings(const pipeline::Job& job, bool changed_only) {
  std::cout << fmt::format("# {} ({}): key = value  [default; range; hash it enters] doc\n", job.name,
                           job.source.string());
  for (const auto& s : pipeline::job_settings(job)) {
    if (changed_only && s.value == s.fallback) continue;
    const std::string stage = s.stage.empty() ? "no hash" : s.stage;
    std::cout << fmt::format("{} = {}  [default {}; {}; {}] {}\n", s.key, s.value, s.fallback, s.range, stage, s.doc);
  }
}

}  // namespace

void add_config_commands(CLI::App& app) {
  auto args = std::make_shared<ConfigArgs>();
  auto* config = app.add_subcommand("config", "print the resolved job: every key with its value, default, range, doc");
  config->add_option("job", args->job, "job file (YAML)")->required()->check(CLI::ExistingFile);
  config->add_option("--set", args->sets, "override a job value, e.g. --set stages.cv.gp.restarts=5 (repeatable)");
  config->add_flag("--changed", args->changed_only, "only the keys whose value differs from the default");
  config->callback([args] { print_settings(pipeline::load_job(args->job, args->sets), args->changed_only); });

  auto* schema = app.add_subcommand("schema", "print the job file's JSON schema (schemas/job.schema.json)");
  schema->callback([] { std::cout << pipeline::job_schema(); });
}

}  // namespace debias::cli
