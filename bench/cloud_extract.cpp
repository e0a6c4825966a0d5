// Read + keypoints + features on the real KITTI snippets (6 sequences x 10 frames, ~123k
// points each): frames/s on 1 and 2 threads, and peak RSS. Thresholds are chosen once per
// sequence beforehand (as the extract stage does), from the even frames.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <map>

#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/kitti.hpp"

namespace {

using namespace debias;
namespace fs = std::filesystem;

struct Frame {
  fs::path path;
  const cloud::ExtractionConfig* config;
};

struct Data {
  std::map<std::string, cloud::ExtractionConfig> configs;
  std::vector<Frame> frames;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    const fs::path root = fs::path(DEBIAS_DATA_DIR) / "kitti-snippets";
    for (const std::string seq : {"00", "01", "02", "03", "04", "05"}) {
      const io::KittiSequence s(root, seq);
      std::vector<io::Scan> sample;
      for (std::size_t f = 0; f < s.size(); f += 2) sample.push_back(s.read_scan(f));
      cloud::ExtractionConfig c;
      c.set_thresholds(cloud::choose_thresholds(sample, 0.05, c));
      out.configs[seq] = c;
    }
    for (const std::string seq : {"00", "01", "02", "03", "04", "05"}) {
      const io::KittiSequence s(root, seq);
      for (std::size_t f = 0; f < s.size(); ++f) out.frames.push_back({s.scan_path(f), &out.configs.at(seq)});
    }
    return out;
  }();
  return d;
}

double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// One frame as the extract stage runs it: read, keypoints, every registered feature.
double process(const Frame& f) {
  const io::Scan scan = io::read_velodyne_bin(f.path);
  const cloud::KeypointCloud kp = cloud::extract_keypoints(scan, *f.config);
  double checksum = static_cast<double>(kp.size());
  for (const auto& spec : features::feature_registry().specs()) checksum += spec.compute(kp).sum();
  return checksum;
}

void BM_ReadKeypointsFeatures(benchmark::State& state) {
  const auto& d = data();
  const int threads = static_cast<int>(state.range(0));
  tbb::task_arena arena(threads);
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    std::vector<double> sums(d.frames.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, d.frames.size(), [&](std::size_t i) { sums[i] = process(d.frames[i]); });
    });
    benchmark::DoNotOptimize(sums.data());
  }
  const auto frames = static_cast<double>(state.iterations() * d.frames.size());
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  // CPU of all threads per frame: on a machine shared with other jobs wall time overstates the
  // cost; 1000 / cpu_ms_per_frame * cores is the rate on idle cores.
  state.counters["cpu_ms_per_frame"] = 1000.0 * (process_cpu_s() - cpu0) / frames;
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_ReadKeypointsFeatures)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// Stages alone, one thread, per frame.
void BM_Read(benchmark::State& state) {
  const auto& d = data();
  std::size_t i = 0;
  for (auto _ : state) {
    auto scan = io::read_velodyne_bin(d.frames[i++ % d.frames.size()].path);
    benchmark::DoNotOptimize(scan.points.data());
  }
}
BENCHMARK(BM_Read)->Unit(benchmark::kMillisecond);

std::vector<io::Scan> all_scans() {
  std::vector<io::Scan> scans;
  for (const auto& f : data().frames) scans.push_back(io::read_velodyne_bin(f.path));
  return scans;
}

void BM_Keypoints(benchmark::State& state) {
  const auto& d = data();
  static const auto scans = all_scans();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % scans.size();
    auto kp = cloud::extract_keypoints(scans[k], *d.frames[k].config);
    benchmark::DoNotOptimize(kp.points.data());
  }
}
BENCHMARK(BM_Keypoints)->Unit(benchmark::kMillisecond);

void BM_KeypointsKdTree(benchmark::State& state) {
  const auto& d = data();
  static const auto scans = all_scans();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % scans.size();
    auto c = *d.frames[k].config;
    c.search = cloud::NeighbourSearch::kKdTree;
    auto kp = cloud::extract_keypoints(scans[k], c);
    benchmark::DoNotOptimize(kp.points.data());
  }
}
BENCHMARK(BM_KeypointsKdTree)->Unit(benchmark::kMillisecond)->Iterations(12);

void BM_Features(benchmark::State& state) {
  const auto& d = data();
  static const auto scans = all_scans();
  const auto kp = cloud::extract_keypoints(scans[0], *d.frames[0].config);
  for (auto _ : state) {
    double s = 0.0;
    for (const auto& spec : features::feature_registry().specs()) s += spec.compute(kp).sum();
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_Features)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
