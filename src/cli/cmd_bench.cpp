#include <iostream>

#include "commands.hpp"
#include "debias/pipeline/bench.hpp"

namespace debias::cli {

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench",
      "throughput of extraction and odometry on a job's sequence -> results/bench/<job>/bench_<seq>.{json,md}");
  struct Args {
    std::string job;
    std::vector<std::string> sets;
    pipeline::BenchOptions options;
    std::string out;
    int threads = -1;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("job", a->job, "job file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", a->sets, "override a job value (repeatable)");
  cmd->add_option("--sequence", a->options.sequence, "sequence (default: the first)");
  cmd->add_option("--frames", a->options.frames, "frames measured")->capture_default_str();
  cmd->add_option("--repeats", a->options.repeats, "runs; the median is reported")->capture_default_str();
  cmd->add_option("--out", a->out, "output folder (default results/bench/<job>)");
  cmd->add_option("--threads", a->threads, "threads for extraction (0 = all cores)");
  cmd->callback([a] {
    auto sets = a->sets;
    if (a->threads >= 0) sets.push_back("threads=" + std::to_string(a->threads));
    a->options.out = a->out;
    std::cout << pipeline::run_bench(pipeline::load_job(a->job, sets), a->options);
  });
}

}  // namespace debias::cli
