// Simulator throughput: full-resolution HDL-64E frames along KITTI 04, on a 2-thread arena.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <sys/resource.h>

#include <memory>

#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

namespace {

using namespace debias::sim;

// Process CPU time over all threads: on a shared machine the wall clock measures the load of
// other jobs as much as the simulator, so the benchmark also reports CPU seconds per frame.
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

const SimTrajectory& trajectory() {
  static const SimTrajectory t =
      load_kitti_trajectory(std::string(DEBIAS_DATA_DIR) + "/kitti-gt/poses/04.txt", std::nullopt, std::nullopt, 100);
  return t;
}

// args: 0 = ideal sensor, 1 = all biases but the footprint, 2 = all biases (7 sub-rays a beam)
void BM_SimFrame(benchmark::State& state) {
  SimConfig c;
  const auto mode = state.range(0);
  if (mode >= 1) c.biases = BiasConfig::all();
  if (mode == 1) c.biases.footprint.enabled = false;
  const Simulator sim(c, trajectory().T_w_s, trajectory().times);
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  std::size_t k = 0, points = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    arena.execute([&] {
      const auto scan = sim.frame(k % sim.size());
      points += scan.size();
      benchmark::DoNotOptimize(scan.points.data());
    });
    ++k;
  }
  const double cpu = (process_cpu_seconds() - cpu0) / static_cast<double>(std::max<std::size_t>(k, 1));
  state.counters["cpu_s_per_frame"] = cpu;
  // What two otherwise idle cores would give, if the work splits evenly (it is embarrassingly
  // parallel over firing columns).
  state.counters["fps_2cores_from_cpu"] = 2.0 / cpu;
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
  state.counters["points_per_frame"] = static_cast<double>(points) / static_cast<double>(std::max<std::size_t>(k, 1));
  state.SetLabel(mode == 0 ? "ideal" : mode == 1 ? "biases, no footprint" : "all biases, footprint 7 rays");
}
BENCHMARK(BM_SimFrame)
    ->ArgsProduct({{0, 1, 2}, {1, 2}})
    ->ArgNames({"mode", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_SimWorldBuild(benchmark::State& state) {
  for (auto _ : state) {
    const Simulator sim(SimConfig{}, trajectory().T_w_s, trajectory().times);
    benchmark::DoNotOptimize(&sim);
  }
}
BENCHMARK(BM_SimWorldBuild)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
