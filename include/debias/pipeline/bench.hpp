#pragma once
// `debias bench`: end-to-end throughput of the per-frame stages on a job's data, measured the
// way the stages run (extraction one TBB task per frame, odometry frames in order), without the
// store, so the figures are the stages' own cost.
#include <filesystem>
#include <string>

#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

struct BenchOptions {
  std::string sequence;       ///< empty = the job's first sequence
  std::size_t frames = 100;   ///< frames measured (from frame 0)
  int repeats = 3;            ///< the median of this many runs is reported
  std::filesystem::path out;  ///< folder for bench.json / bench.md (default results/bench/<job>)
};

/// Runs the benchmark and writes <out>/bench_<seq>.json and .md; returns the markdown.
std::string run_bench(const Job& job, const BenchOptions& options);

}  // namespace debias::pipeline
