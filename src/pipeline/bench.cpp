#include "debias/pipeline/bench.hpp"
#include "debias/base/median.hpp"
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

using base::median;

// The job's sequence `name` (empty = the first).
std::shared_ptr<SequenceSource> find_sequence(const Job& job, const std::string& name) {
  for (const auto& s : open_sequences(job))
    if (name.empty() || s->name() == name) return s;
  throw InputError("bench: the job has no sequence '" + name + "'");
}

// The thresholds the extract stage would choose, from every tenth scan.
cloud::ExtractionConfig chosen_config(const Job& job, const std::vector<io::Scan>& scans) {
  cloud::ExtractionConfig config = job.extract.config;
  const std::size_t n = scans.size();
  std::vector<io::Scan> sample;
  for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 10)) sample.push_back(scans[i]);
  cloud::ThresholdOptions topt;
  topt.intensity_share = job.extract.intensity_share;
  const auto t = cloud::choose_thresholds(sample, job.extract.target_fraction, config, topt);
  if (job.extract.auto_intensity) config.eps_intensity = t.eps_intensity;
  if (job.extract.auto_planarity) config.eps_planarity = t.eps_planarity;
  return config;
}

// Seconds of each run of keypoints and every feature, one task per frame; `keypoints` keeps the last run's.
std::vector<double> time_extraction(tbb::task_arena& arena, const std::vector<io::Scan>& scans,
                                    const cloud::ExtractionConfig& config, int repeats,
                                    std::vector<cloud::KeypointCloud>& keypoints) {
  const auto names = features::feature_registry().names();
  const std::size_t n = scans.size();
  keypoints.assign(n, {});
  std::vector<double> runs;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        keypoints[i] = cloud::extract_keypoints(scans[i], config);
        for (const auto& f : names) (void)features::compute_feature(f, keypoints[i]);
      });
    });
    runs.push_back(since(t0));
  }
  return runs;
}

// Odometry on one thread, as the per-sequence task runs it when sequences fill the cores.
std::vector<double> time_odometry(const Job& job, const std::vector<cloud::KeypointCloud>& keypoints,
                                  const std::vector<double>& times, int repeats) {
  tbb::task_arena single(1);
  geometry::Trajectory poses;
  std::vector<double> runs;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    single.execute([&] {
      odometry::LidarOdometry odom(job.odometry);
      poses.clear();
      for (std::size_t i = 0; i < keypoints.size(); ++i)
        poses.push_back(odom.register_frame(keypoints[i], times[i]).T_w_s);
    });
    runs.push_back(since(t0));
  }
  return runs;
}

struct Measured {
  std::size_t frames = 0;
  int threads = 0;
  double points_per_frame = 0.0, keypoints_per_frame = 0.0;
  double read_s = 0.0;
  std::vector<double> extract_runs, odometry_runs;
};

nlohmann::json bench_json(const Job& job, const std::string& sequence, const BenchOptions& options, const Measured& m) {
  const double n = static_cast<double>(m.frames);
  const double ex = median(m.extract_runs), od = median(m.odometry_runs);
  return {{"job", job.name},
          {"sequence", sequence},
          {"frames", m.frames},
          {"threads", m.threads},
          {"repeats", options.repeats},
          {"points_per_frame", m.points_per_frame},
          {"keypoints_per_frame", m.keypoints_per_frame},
          {"scan_source_s", m.read_s},
          {"extract_median_s", ex},
          {"extract_frames_per_s", n / ex},
          {"odometry_1thread_median_s", od},
          {"odometry_frames_per_s", n / od},
          // Extraction of frame k+1 overlaps odometry of frame k when sequences run side by side;
          // the serial sum is the conservative figure for one sequence alone.
          {"extract_plus_odometry_frames_per_s", n / (ex + od)},
          {"extract_runs_s", m.extract_runs},
          {"odometry_runs_s", m.odometry_runs}};
}

std::string bench_markdown(const Job& job, const std::string& sequence, const BenchOptions& options,
                           const Measured& m) {
  const double n = static_cast<double>(m.frames);
  const double ex = median(m.extract_runs), od = median(m.odometry_runs);
  return fmt::format(
      "# debias bench: {} / {}\n\n{} frames, {:.0f} points and {:.0f} keypoints a frame, {} threads, median of {} "
      "runs.\n\n"
      "| What | seconds | frames/s |\n|---|---|---|\n"
      "| scans from the dataset ({}) | {:.2f} | {:.1f} |\n"
      "| keypoints + all features ({} threads, one task per frame) | {:.2f} | {:.1f} |\n"
      "| odometry (1 thread) | {:.2f} | {:.1f} |\n"
      "| extract + odometry, one sequence | {:.2f} | {:.1f} |\n",
      job.name, sequence, m.frames, m.points_per_frame, m.keypoints_per_frame, m.threads, options.repeats,
      job.dataset.kind == DatasetSpec::Kind::kSim ? "simulated" : "read from " + to_string(job.dataset.kind) + " files",
      m.read_s, n / m.read_s, m.threads, ex, n / ex, od, n / od, ex + od, n / (ex + od));
}

}  // namespace

std::string run_bench(const Job& job, const BenchOptions& options) {
  const auto seq = find_sequence(job, options.sequence);
  Measured m;
  m.frames = std::min(options.frames, seq->size());
  const std::size_t n = m.frames;
  m.threads = job.threads > 0 ? job.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(m.threads);

  // The scans are produced once (reading or simulating is the dataset's cost, measured apart).
  std::vector<io::Scan> scans(n);
  const auto t_read = Clock::now();
  arena.execute([&] { tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { scans[i] = seq->scan(i); }); });
  m.read_s = since(t_read);

  std::vector<cloud::KeypointCloud> keypoints;
  m.extract_runs = time_extraction(arena, scans, chosen_config(job, scans), options.repeats, keypoints);
  m.odometry_runs = time_odometry(job, keypoints, seq->times(), options.repeats);
  std::size_t kp = 0, pts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    kp += keypoints[i].size();
    pts += scans[i].size();
  }
  m.points_per_frame = static_cast<double>(pts) / static_cast<double>(n);
  m.keypoints_per_frame = static_cast<double>(kp) / static_cast<double>(n);

  const std::string md = bench_markdown(job, seq->name(), options, m);
  const auto out = options.out.empty() ? std::filesystem::path("results") / "bench" / job.name : options.out;
  std::filesystem::create_directories(out);
  base::write_file_atomically(out / ("bench_" + seq->name() + ".json"),
                              bench_json(job, seq->name(), options, m).dump(2) + "\n");
  base::write_file_atomically(out / ("bench_" + seq->name() + ".md"), md);
  return md;
}

}  // namespace debias::pipeline
