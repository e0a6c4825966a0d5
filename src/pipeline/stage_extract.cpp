// extract: scans -> keypoints and feature vectors, one TBB task per frame.
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <future>
#include <memory>

#include "debias/base/error.hpp"
#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
#include "debias/pipeline/stop.hpp"
#include "stage_common.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

// Frames of the sample for automatic thresholds: evenly spaced over the sequence.
std::vector<std::size_t> sample_frames(std::size_t n, int count) {
  std::vector<std::size_t> frames;
  const std::size_t k = std::min<std::size_t>(n, static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < k; ++i) frames.push_back(k == 1 ? 0 : i * (n - 1) / (k - 1));
  return frames;
}

struct FrameOutput {
  io::RowMatrixXf keypoints;
  Eigen::RowVectorXd features;
  Eigen::RowVectorXd stats;
  bool has_times = false;
};

FrameOutput process_frame(const SequenceSource& seq, std::size_t frame, const cloud::ExtractionConfig& config,
                          const std::vector<std::string>& feature_names) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::Scan scan = seq.scan(frame);
  const cloud::KeypointCloud kp = cloud::extract_keypoints(scan, config);
  FrameOutput out;
  out.keypoints = keypoints_to_matrix(kp);
  out.has_times = kp.has_times;
  // Features and stats describe the paper's keypoints only; the ground samples are for the
  // odometry (stored with the keypoints, flagged kGroundSample).
  const cloud::KeypointCloud paper = cloud::paper_keypoints(kp);
  std::vector<Eigen::VectorXd> parts;
  Eigen::Index total = 0;
  for (const auto& name : feature_names) {
    parts.push_back(features::compute_feature(name, paper));
    total += parts.back().size();
  }
  out.features.resize(total);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    out.features.segment(at, p.size()) = p.transpose();
    at += p.size();
  }
  std::size_t planar = 0;
  for (const auto& k : paper.points) planar += k.planar() ? 1 : 0;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats.resize(6);
  out.stats << static_cast<double>(scan.size()), static_cast<double>(paper.points.size()), static_cast<double>(planar),
      static_cast<double>(kp.ground_points), static_cast<double>(scan.dropped_nonfinite), secs;
  return out;
}

// Progress of an unfinished extraction lives beside the stage file in <seq>/extract.partial/:
// the thresholds (meta.h5) and one small file per batch of frames, each written under a
// temporary name and renamed, so a killed run loses at most the batch it was writing. The stage
// file is written once, from the batches, when every frame is done.
struct PartialExtraction {
  fs::path dir;
  explicit PartialExtraction(fs::path d) : dir(std::move(d)) {}
  [[nodiscard]] fs::path meta() const { return dir / "meta.h5"; }
  [[nodiscard]] fs::path batch(std::size_t first) const {
    char buf[32];
    std::snprintf(buf, sizeof buf, "batch_%06zu.h5", first);
    return dir / buf;
  }
  [[nodiscard]] std::vector<fs::path> batches() const {
    std::vector<fs::path> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::directory_iterator(dir)) {
      const auto name = e.path().filename().string();
      if (name.rfind("batch_", 0) == 0 && e.path().extension() == ".h5") out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
};

void write_atomically(const fs::path& path, const std::function<void(io::H5Store&)>& fill) {
  io::H5Store s(path, io::H5Store::Mode::kWrite);
  fill(s);
  s.commit_file();
}

// Whether an interrupted extraction under the same key can be continued; otherwise its leftovers
// are removed. Either way the partial folder exists afterwards.
bool resume_partial(const PartialExtraction& partial, const std::string& key, bool force) {
  bool resumed = false;
  if (!force && fs::exists(partial.meta())) {
    try {
      resumed = io::H5Store(partial.meta(), io::H5Store::Mode::kRead).string_attribute("/", "key") == key;
    } catch (const InputError&) {
      resumed = false;  // an unreadable leftover is recomputed, not trusted
    }
  }
  if (!resumed) fs::remove_all(partial.dir);
  fs::create_directories(partial.dir);
  return resumed;
}

// The sequence's thresholds: those an interrupted run chose, or chosen now from a sample of
// frames and kept beside the batches.
cloud::ExtractionConfig sequence_config(const ExtractStage& stage, const SequenceSource& seq,
                                        const PartialExtraction& partial, const std::string& key, bool resumed) {
  cloud::ExtractionConfig config = stage.config;
  if (resumed) {
    io::H5Store meta(partial.meta(), io::H5Store::Mode::kRead);
    config.eps_intensity = meta.double_attribute("/", "eps_intensity");
    config.eps_planarity = meta.double_attribute("/", "eps_planarity");
    return config;
  }
  if (stage.auto_intensity || stage.auto_planarity) {
    std::vector<io::Scan> sample;
    for (std::size_t f : sample_frames(seq.size(), stage.sample_frames)) sample.push_back(seq.scan(f));
    cloud::ThresholdOptions topt;
    topt.intensity_share = stage.intensity_share;
    const cloud::Thresholds t = cloud::choose_thresholds(sample, stage.target_fraction, config, topt);
    if (stage.auto_intensity) config.eps_intensity = t.eps_intensity;
    if (stage.auto_planarity) config.eps_planarity = t.eps_planarity;
  }
  write_atomically(partial.meta(), [&](io::H5Store& m) {
    m.set_attribute("/", "key", key);
    m.set_attribute("/", "eps_intensity", config.eps_intensity);
    m.set_attribute("/", "eps_planarity", config.eps_planarity);
  });
  return config;
}

// Frames already stored by an interrupted run are not recomputed.
std::vector<std::size_t> frames_to_do(const PartialExtraction& partial, std::size_t frames) {
  std::vector<bool> done(frames, false);
  for (const auto& b : partial.batches()) {
    io::H5Store s(b, io::H5Store::Mode::kRead);
    for (const auto& f : s.list("frame_features")) done[std::stoul(f)] = true;
  }
  std::vector<std::size_t> todo;
  for (std::size_t f = 0; f < frames; ++f)
    if (!done[f]) todo.push_back(f);
  return todo;
}

void write_batch(const fs::path& path, const std::vector<std::size_t>& frames, const std::vector<FrameOutput>& outs) {
  write_atomically(path, [&](io::H5Store& s) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::size_t f = frames[i];
      const auto& o = outs[i];
      s.write(frame_path("keypoints", f), o.keypoints, keypoint_meta());
      s.set_attribute(frame_path("keypoints", f), "has_times", std::int64_t{o.has_times ? 1 : 0});
      s.write(frame_path("frame_stats", f), io::RowMatrixXd(o.stats), {"1|1|1|1|1|s", "none", ""});
      s.write(frame_path("frame_features", f), io::RowMatrixXd(o.features), {"1", "sensor", ""});
    }
  });
}

// Batches bound memory: only batch_frames scans and their keypoints are alive at once.
// A batch is written (HDF5 compresses it, serially: HDF5 takes one call at a time) while the
// next batch's frames are computed, so the cores do not wait for the file.
void extract_batches(const SequenceSource& seq, const std::vector<std::size_t>& todo, std::size_t batch,
                     const cloud::ExtractionConfig& config, const std::vector<std::string>& names,
                     const PartialExtraction& partial, Progress& progress) {
  std::future<void> writing;
  for (std::size_t b = 0; b < todo.size(); b += batch) {
    // Before a batch: the batches written so far stay, and a rerun continues after them.
    if (stop_signal() != 0) {
      if (writing.valid()) writing.get();
      stop_point("extract " + seq.name() + " frame " + std::to_string(todo[b]) + " (" +
                 std::to_string(seq.size() - todo.size() + b) + " of " + std::to_string(seq.size()) +
                 " frames stored in " + partial.dir.string() + ")");
    }
    const std::size_t e = std::min(todo.size(), b + batch);
    auto outs = std::make_shared<std::vector<FrameOutput>>(e - b);
    tbb::parallel_for(b, e, [&](std::size_t i) {
      (*outs)[i - b] = process_frame(seq, todo[i], config, names);
      progress.advance();
    });
    if (writing.valid()) writing.get();  // rethrows a failed write
    std::vector<std::size_t> frames(todo.begin() + static_cast<std::ptrdiff_t>(b),
                                    todo.begin() + static_cast<std::ptrdiff_t>(e));
    writing = std::async(std::launch::async, [path = partial.batch(todo[b]), frames = std::move(frames), outs] {
      write_batch(path, frames, *outs);
    });
  }
  if (writing.valid()) writing.get();
}

// Publishes the stage file from the batches: keypoints (copied compressed, with their attributes),
// [N x D] per feature set and [N x 6] stats, in one group of the store. Returns the stats.
io::RowMatrixXd publish_extraction(const Job& job, const SequenceSource& seq, const fs::path& file,
                                   const std::string& hash, const Inputs& inputs, const cloud::ExtractionConfig& config,
                                   const std::vector<std::string>& names, const PartialExtraction& partial) {
  const auto& registry = features::feature_registry();
  io::RowMatrixXd stats(static_cast<Eigen::Index>(seq.size()), 6);
  std::vector<io::RowMatrixXd> feats;
  for (const auto& n : names) feats.emplace_back(static_cast<Eigen::Index>(seq.size()), registry.at(n).dimension);
  io::H5Store store = begin_stage_file(file, kExtract, "extract", hash, inputs);
  for (const auto& b : partial.batches()) {
    io::H5Store s(b, io::H5Store::Mode::kRead);
    for (const auto& name : s.list("frame_features")) {
      const std::size_t f = std::stoul(name);
      // The keypoints are most of the bytes: copied compressed, with their attributes.
      const std::string kp = frame_path("keypoints", f);
      store.copy_from(s, kp, kExtract + "/" + kp);
      const auto row = s.read_matrix(frame_path("frame_features", f));
      stats.row(static_cast<Eigen::Index>(f)) = s.read_matrix(frame_path("frame_stats", f)).row(0);
      Eigen::Index at = 0;
      for (std::size_t k = 0; k < names.size(); ++k) {
        const Eigen::Index d = feats[k].cols();
        feats[k].row(static_cast<Eigen::Index>(f)) = row.block(0, at, 1, d);
        at += d;
      }
    }
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    store.write(kExtract + "/features/" + names[k], feats[k], {"1", "sensor", registry.at(names[k]).description});
  }
  store.write(kExtract + "/stats", stats,
              {"points|keypoints|planar|ground|dropped_nonfinite|seconds", "none",
               "columns: input points, keypoints, planar keypoints, ground points, non-finite dropped, seconds"});
  store.set_attribute(kExtract, "eps_intensity", config.eps_intensity);
  store.set_attribute(kExtract, "eps_planarity", config.eps_planarity);
  store.set_attribute(kExtract, "target_fraction", job.extract.target_fraction);
  store.set_attribute(kExtract, "vertical_angle_correction_deg", job.dataset.vertical_angle_correction_deg);
  store.set_attribute(kExtract, "frames", static_cast<std::int64_t>(seq.size()));
  publish_stage_file(store, kExtract, job, seq.name());
  return stats;
}

void extract_sequence(const StageContext& ctx, const SequenceSource& seq) {
  const Job& job = ctx.job;
  const fs::path file = stage_file(job, seq.name(), kExtract);
  const std::string hash = job.hash("extract", seq.name());
  const Inputs inputs = extract_inputs(seq);
  const std::string key = stage_key(hash, inputs);
  if (!ctx.options.force && is_current(file, kExtract, key)) {
    spdlog::info("extract {}: complete for this job, skipped", seq.name());
    return;
  }
  const PartialExtraction partial(file.parent_path() / "extract.partial");
  const bool resumed = resume_partial(partial, key, ctx.options.force);
  const cloud::ExtractionConfig config = sequence_config(job.extract, seq, partial, key, resumed);
  spdlog::info("extract {}: {} frames, eps_I = {:.4g}, eps_p = {:.4g}{}", seq.name(), seq.size(), config.eps_intensity,
               config.eps_planarity, resumed ? " (resuming)" : "");
  const std::vector<std::string> names = features::feature_registry().names();
  const std::vector<std::size_t> todo = frames_to_do(partial, seq.size());
  Progress progress("extract " + seq.name(), seq.size());
  progress.advance(seq.size() - todo.size());
  extract_batches(seq, todo, job.extract.batch_frames, config, names, partial, progress);
  progress.finish();
  const io::RowMatrixXd stats = publish_extraction(job, seq, file, hash, inputs, config, names, partial);
  fs::remove_all(partial.dir);
  const double kept = stats.col(1).sum() / std::max(1.0, stats.col(0).sum());
  const std::size_t dropped = static_cast<std::size_t>(stats.col(4).sum());
  if (dropped > 0) spdlog::warn("extract {}: {} non-finite points dropped over the sequence", seq.name(), dropped);
  spdlog::info("extract {}: kept {:.2f} % of points as keypoints, {:.1f} frames/s", seq.name(), 100.0 * kept,
               progress.rate());
}

}  // namespace

void run_extract(const StageContext& ctx) {
  for (const auto& seq : ctx.selected()) extract_sequence(ctx, *seq);
}

}  // namespace debias::pipeline
