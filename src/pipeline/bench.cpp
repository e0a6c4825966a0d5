#include "debias/pipeline/bench.hpp"
#include "debias/base/text_file.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "debias/base/error.hpp"
#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/odometry/lidar_odometry.hpp"
#include "debias/pipeline/dataset.hpp"

namespace debias::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

}  // namespace

std::string run_bench(const Job& job, const BenchOptions& options) {
  auto sequences = open_sequences(job);
  std::shared_ptr<SequenceSource> seq;
  for (const auto& s : sequences)
    if (options.sequence.empty() || s->name() == options.sequence) {
      seq = s;
      break;
    }
  if (!seq) throw InputError("bench: the job has no sequence '" + options.sequence + "'");
  const std::size_t n = std::min(options.frames, seq->size());
  const int threads = job.threads > 0 ? job.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);

  // The scans are produced once (reading or simulating is the dataset's cost, measured apart).
  std::vector<io::Scan> scans(n);
  const auto t_read = Clock::now();
  arena.execute([&] { tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { scans[i] = seq->scan(i); }); });
  const double read_s = since(t_read);

  cloud::ExtractionConfig config = job.extract.config;
  {
    std::vector<io::Scan> sample;
    for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 10)) sample.push_back(scans[i]);
    cloud::ThresholdOptions topt;
    topt.intensity_share = job.extract.intensity_share;
    const auto t = cloud::choose_thresholds(sample, job.extract.target_fraction, config, topt);
    if (job.extract.auto_intensity) config.eps_intensity = t.eps_intensity;
    if (job.extract.auto_planarity) config.eps_planarity = t.eps_planarity;
  }
  const auto names = features::feature_registry().names();
  std::vector<cloud::KeypointCloud> keypoints(n);
  std::vector<double> extract_runs, odometry_runs;
  for (int r = 0; r < options.repeats; ++r) {
    const auto t0 = Clock::now();
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        keypoints[i] = cloud::extract_keypoints(scans[i], config);
        for (const auto& f : names) (void)features::compute_feature(f, keypoints[i]);
      });
    });
    extract_runs.push_back(since(t0));
  }
  // Odometry on one thread, as the per-sequence task runs it when sequences fill the cores.
  tbb::task_arena single(1);
  geometry::Trajectory poses;
  for (int r = 0; r < options.repeats; ++r) {
    const auto t0 = Clock::now();
    single.execute([&] {
      odometry::LidarOdometry odom(job.odometry);
      poses.clear();
      for (std::size_t i = 0; i < n; ++i) poses.push_back(odom.register_frame(keypoints[i], seq->times()[i]).T_w_s);
    });
    odometry_runs.push_back(since(t0));
  }
  const double ex = median(extract_runs), od = median(odometry_runs);
  std::size_t kp = 0, pts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    kp += keypoints[i].size();
    pts += scans[i].size();
  }
  // Extraction of frame k+1 overlaps odometry of frame k when sequences run side by side; the
  // serial sum is the conservative figure for one sequence alone.
  const double combined = static_cast<double>(n) / (ex + od);
  nlohmann::json j = {{"job", job.name},
                      {"sequence", seq->name()},
                      {"frames", n},
                      {"threads", threads},
                      {"repeats", options.repeats},
                      {"points_per_frame", static_cast<double>(pts) / static_cast<double>(n)},
                      {"keypoints_per_frame", static_cast<double>(kp) / static_cast<double>(n)},
                      {"scan_source_s", read_s},
                      {"extract_median_s", ex},
                      {"extract_frames_per_s", static_cast<double>(n) / ex},
                      {"odometry_1thread_median_s", od},
                      {"odometry_frames_per_s", static_cast<double>(n) / od},
                      {"extract_plus_odometry_frames_per_s", combined},
                      {"extract_runs_s", extract_runs},
                      {"odometry_runs_s", odometry_runs}};
  const std::string md = fmt::format(
      "# debias bench: {} / {}\n\n{} frames, {:.0f} points and {:.0f} keypoints a frame, {} threads, median of {} "
      "runs.\n\n"
      "| What | seconds | frames/s |\n|---|---|---|\n"
      "| scans from the dataset ({}) | {:.2f} | {:.1f} |\n"
      "| keypoints + all features ({} threads, one task per frame) | {:.2f} | {:.1f} |\n"
      "| odometry (1 thread) | {:.2f} | {:.1f} |\n"
      "| extract + odometry, one sequence | {:.2f} | {:.1f} |\n",
      job.name, seq->name(), n, static_cast<double>(pts) / static_cast<double>(n),
      static_cast<double>(kp) / static_cast<double>(n), threads, options.repeats,
      job.dataset.kind == DatasetSpec::Kind::kSim ? "simulated" : "read from " + to_string(job.dataset.kind) + " files",
      read_s, static_cast<double>(n) / read_s, threads, ex, static_cast<double>(n) / ex, od,
      static_cast<double>(n) / od, ex + od, combined);
  const auto out = options.out.empty() ? std::filesystem::path("results") / "bench" / job.name : options.out;
  std::filesystem::create_directories(out);
  base::write_file_atomically(out / ("bench_" + seq->name() + ".json"), j.dump(2) + "\n");
  base::write_file_atomically(out / ("bench_" + seq->name() + ".md"), md);
  return md;
}

}  // namespace debias::pipeline
