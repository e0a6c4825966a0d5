// Map building cost: one real KITTI scan into an octree, the mean map entropy of a KITTI cloud,
// and a long simulated drive (time per frame, octree memory as the map grows, peak RSS).
// DEBIAS_BENCH_MAP_FRAMES sets the length of the simulated drive (default 400 frames, 1 m apart).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>

#include "debias/io/kitti.hpp"
#include "debias/map/build.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

namespace {

using namespace debias;

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// VmHWM, not getrusage's ru_maxrss: the kernel folds the current RSS into ru_maxrss lazily, so
// mid-run it can read lower than the resident size.
double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  return 0.0;
}

double current_rss_mb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return static_cast<double>(resident) * 4096.0 / 1048576.0;  // MiB, as peak_rss_mb
}

std::vector<Eigen::Vector3f> to_points(const io::Scan& s) {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(s.size());
  for (const auto& p : s.points) pts.emplace_back(p.x, p.y, p.z);
  return pts;
}

const std::vector<Eigen::Vector3f>& kitti_scan() {
  static const auto pts = to_points(
      io::read_velodyne_bin(std::string(DEBIAS_DATA_DIR) + "/kitti-snippets/sequences/00/velodyne/000000.bin"));
  return pts;
}

// One 120k-point KITTI scan into an empty map; args: resolution [cm], max range [m], threads.
void BM_InsertKittiScan(benchmark::State& state) {
  map::MapConfig c;
  c.resolution = static_cast<double>(state.range(0)) / 100.0;
  c.max_range = static_cast<double>(state.range(1));
  c.min_range = 2.0;
  tbb::task_arena arena(static_cast<int>(state.range(2)));
  std::size_t voxels = 0, bytes = 0;
  const double cpu0 = process_cpu_seconds();
  std::size_t n = 0;
  for (auto _ : state) {
    map::OccupancyMap m(c);
    arena.execute([&] { m.insert(kitti_scan(), geometry::Mat4::Identity()); });
    state.PauseTiming();
    const auto s = m.stats();
    voxels = s.occupied_voxels;
    bytes = s.memory_bytes;
    state.ResumeTiming();
    ++n;
  }
  state.counters["cpu_s_per_scan"] = (process_cpu_seconds() - cpu0) / static_cast<double>(std::max<std::size_t>(n, 1));
  state.counters["occupied_voxels"] = static_cast<double>(voxels);
  state.counters["tree_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["points"] = static_cast<double>(kitti_scan().size());
}
BENCHMARK(BM_InsertKittiScan)
    ->Args({20, 40, 2})
    ->Args({20, 40, 1})
    ->Args({10, 40, 2})
    ->Args({20, 80, 2})
    ->ArgNames({"res_cm", "range_m", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// Mean map entropy of one KITTI scan (all returns within 40 m; 200k queries at most).
void BM_MeanMapEntropyKittiScan(benchmark::State& state) {
  std::vector<Eigen::Vector3f> cloud;
  map::append_world_points(kitti_scan(), geometry::Mat4::Identity(), 1, 2.0, 40.0, cloud);
  map::EntropyResult r;
  tbb::task_arena arena(2);
  for (auto _ : state) arena.execute([&] { r = map::mean_map_entropy(cloud); });
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["queries_used"] = static_cast<double>(r.used);
  state.counters["mean_neighbours"] = r.mean_neighbours;
}
BENCHMARK(BM_MeanMapEntropyKittiScan)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);

// A long simulated drive (straight road with hills, 1 m a frame, HDL-64E at half the azimuth
// resolution, ~60k returns a frame) mapped at 0.2 m / 40 m. Simulation is excluded from the map
// time; the octree size is recorded every quarter of the drive to show how memory grows.
void BM_LongSimulatedDrive(benchmark::State& state) {
  const char* env = std::getenv("DEBIAS_BENCH_MAP_FRAMES");
  const std::size_t frames = env != nullptr ? std::stoul(env) : 400;
  sim::PathConfig pc;
  pc.kind = sim::PathKind::kHills;
  pc.length = static_cast<double>(frames - 1);
  const auto traj = sim::builtin_path(pc);
  sim::SimConfig sc;
  sc.sensor.azimuth_steps = 1000;
  const double rss_before_world = current_rss_mb();
  const sim::Simulator simulator(sc, traj.T_w_s, traj.times);
  const double rss_world = current_rss_mb() - rss_before_world;
  map::MapConfig mc;
  mc.min_range = 2.0;
  tbb::task_arena arena(2);
  for (auto _ : state) {
    map::OccupancyMap m(mc);
    std::vector<Eigen::Vector3f> cloud;
    double map_s = 0, map_cpu = 0;
    std::size_t points = 0;
    for (std::size_t k = 0; k < frames; ++k) {
      std::vector<Eigen::Vector3f> pts;
      arena.execute([&] { pts = to_points(simulator.frame(k)); });
      points += pts.size();
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = process_cpu_seconds();
      arena.execute([&] {
        m.insert(pts, traj.T_w_s[k]);
        map::append_world_points(pts, traj.T_w_s[k], 20, mc.min_range, mc.max_range, cloud);
      });
      map_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      map_cpu += process_cpu_seconds() - c0;
      if ((k + 1) % (frames / 4) == 0 || k + 1 == frames) {
        const auto s = m.stats();
        state.counters["tree_MB_at_" + std::to_string(k + 1)] = static_cast<double>(s.memory_bytes) / 1e6;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    map::EntropyResult e;
    arena.execute([&] { e = map::mean_map_entropy(cloud); });
    const double entropy_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto s = m.stats();
    state.counters["frames"] = static_cast<double>(frames);
    state.counters["points_per_frame"] = static_cast<double>(points) / static_cast<double>(frames);
    state.counters["map_s_per_frame"] = map_s / static_cast<double>(frames);
    state.counters["map_cpu_s_per_frame"] = map_cpu / static_cast<double>(frames);
    state.counters["tree_MB"] = static_cast<double>(s.memory_bytes) / 1e6;
    state.counters["occupied_voxels"] = static_cast<double>(s.occupied_voxels);
    state.counters["leaves"] = static_cast<double>(s.leaves);
    state.counters["multi_view_fraction"] = s.multi_view_fraction;
    state.counters["entropy_cloud_points"] = static_cast<double>(cloud.size());
    state.counters["entropy_s"] = entropy_s;
    state.counters["mean_map_entropy"] = e.mean_entropy;
    state.counters["rss_MB_now"] = current_rss_mb();
    state.counters["rss_MB_world"] = rss_world;
    state.counters["peak_rss_MB"] = peak_rss_mb();
  }
}
BENCHMARK(BM_LongSimulatedDrive)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
