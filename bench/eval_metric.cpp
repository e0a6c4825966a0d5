// The KITTI metric over all of kitti-gt (11 sequences, 23,201 poses) against a perturbed copy.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "debias/eval/kitti_metric.hpp"
#include "debias/io/kitti.hpp"

namespace {

namespace fs = std::filesystem;
using namespace debias;
using geometry::Mat4;
using geometry::Trajectory;

const fs::path kPoses = fs::path(DEBIAS_DATA_DIR) / "kitti-gt" / "poses";

std::string seq_name(int i) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02d", i);
  return buf;
}

// snprintf rather than string + ".txt", which trips GCC 12's -Wrestrict false positive at -O3.
fs::path pose_file(const fs::path& dir, int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d.txt", i);
  return dir / buf;
}

struct Data {
  std::vector<Trajectory> gt, perturbed;
  fs::path dir;  // perturbed copies as KITTI files, for the end-to-end case
  std::size_t poses = 0;
};

// Every frame-to-frame step gets a small constant bias (1 cm up, 0.01 deg pitch), as odometry
// with a systematic error would.
const Data& data() {
  static const Data d = [] {
    Data x;
    x.dir = fs::temp_directory_path() / "debias_bench_eval";
    fs::create_directories(x.dir);
    geometry::Vec6 b;
    b << 0.0, -0.01, 0.0, 0.00017, 0.0, 0.0;
    const Mat4 B = geometry::se3_exp(b);
    for (int i = 0; i <= 10; ++i) {
      Trajectory gt = io::read_poses(pose_file(kPoses, i));
      Trajectory p{gt[0]};
      for (std::size_t k = 1; k < gt.size(); ++k) p.push_back(p.back() * gt[k - 1].inverse() * gt[k] * B);
      io::write_poses(pose_file(x.dir, i), p);
      x.poses += gt.size();
      x.gt.push_back(std::move(gt));
      x.perturbed.push_back(std::move(p));
    }
    return x;
  }();
  return d;
}

void BM_KittiMetricAllSequences(benchmark::State& state) {
  const Data& d = data();
  auto evaluate_all = [&d] {
    std::vector<eval::SequenceMetrics> seqs;
    for (std::size_t i = 0; i < d.gt.size(); ++i)
      seqs.push_back(eval::evaluate_sequence(seq_name(static_cast<int>(i)), d.gt[i], d.perturbed[i]));
    return eval::pool(seqs);
  };
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_all());
  const eval::Totals totals = evaluate_all();
  state.counters["poses"] = static_cast<double>(d.poses);
  state.counters["segments"] = static_cast<double>(totals.pooled.segments);
  state.counters["t_err_pct"] = totals.pooled.t_err_pct;
  state.counters["poses_per_s"] =
      benchmark::Counter(static_cast<double>(d.poses), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_KittiMetricAllSequences)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Including reading the 22 KITTI text files, as `debias evaluate --gt-dir --result-dir` does.
void BM_KittiMetricAllSequencesWithFileReading(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    std::vector<eval::SequenceMetrics> seqs;
    for (int i = 0; i <= 10; ++i) {
      const Trajectory gt = io::read_poses(pose_file(kPoses, i));
      const Trajectory res = io::read_poses(pose_file(d.dir, i));
      seqs.push_back(eval::evaluate_sequence(seq_name(i), gt, res));
    }
    benchmark::DoNotOptimize(eval::pool(seqs));
  }
  state.counters["poses"] = static_cast<double>(d.poses);
}
BENCHMARK(BM_KittiMetricAllSequencesWithFileReading)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// The largest single sequence (08, 4071 poses) as a per-sequence figure.
void BM_KittiMetricSequence08(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) benchmark::DoNotOptimize(eval::evaluate_sequence("08", d.gt[8], d.perturbed[8]));
  state.counters["poses"] = static_cast<double>(d.gt[8].size());
}
BENCHMARK(BM_KittiMetricSequence08)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
