// extract: scans -> keypoints and feature vectors, one TBB task per frame.
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>

#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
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
  std::vector<Eigen::VectorXd> parts;
  Eigen::Index total = 0;
  for (const auto& name : feature_names) {
    parts.push_back(features::compute_feature(name, kp));
    total += parts.back().size();
  }
  out.features.resize(total);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    out.features.segment(at, p.size()) = p.transpose();
    at += p.size();
  }
  std::size_t planar = 0;
  for (const auto& k : kp.points) planar += k.planar() ? 1 : 0;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats.resize(6);
  out.stats << static_cast<double>(scan.size()), static_cast<double>(kp.points.size()), static_cast<double>(planar),
      static_cast<double>(kp.ground_points), static_cast<double>(scan.dropped_nonfinite), secs;
  return out;
}

void extract_sequence(const StageContext& ctx, const SequenceSource& seq) {
  const Job& job = ctx.job;
  const auto& stage = job.extract;
  io::H5Store store(job.store_path(seq.name()), io::H5Store::Mode::kReadWrite);
  const std::string hash = job.hash("extract");
  if (!ctx.options.force && store.is_complete(kExtract, hash)) {
    spdlog::info("extract {}: complete for this job, skipped", seq.name());
    return;
  }
  const bool resumed = store.begin_group(kExtract, "extract", hash, /*resume=*/!ctx.options.force);

  cloud::ExtractionConfig config = stage.config;
  if (resumed && store.has_attribute(kExtract, "eps_intensity")) {
    config.eps_intensity = store.double_attribute(kExtract, "eps_intensity");
    config.eps_planarity = store.double_attribute(kExtract, "eps_planarity");
  } else if (stage.auto_intensity || stage.auto_planarity) {
    std::vector<io::Scan> sample;
    for (std::size_t f : sample_frames(seq.size(), stage.sample_frames)) sample.push_back(seq.scan(f));
    cloud::ThresholdOptions topt;
    topt.intensity_share = stage.intensity_share;
    const cloud::Thresholds t = cloud::choose_thresholds(sample, stage.target_fraction, config, topt);
    if (stage.auto_intensity) config.eps_intensity = t.eps_intensity;
    if (stage.auto_planarity) config.eps_planarity = t.eps_planarity;
  }
  store.set_attribute(kExtract, "eps_intensity", config.eps_intensity);
  store.set_attribute(kExtract, "eps_planarity", config.eps_planarity);
  store.set_attribute(kExtract, "target_fraction", stage.target_fraction);
  store.set_attribute(kExtract, "vertical_angle_correction_deg", job.dataset.vertical_angle_correction_deg);
  spdlog::info("extract {}: {} frames, eps_I = {:.4g}, eps_p = {:.4g}{}", seq.name(), seq.size(), config.eps_intensity,
               config.eps_planarity, resumed ? " (resuming)" : "");

  const auto& registry = features::feature_registry();
  const std::vector<std::string> names = registry.names();

  // Frames already stored by an interrupted run are not recomputed.
  std::vector<std::size_t> todo;
  for (std::size_t f = 0; f < seq.size(); ++f) {
    if (!(resumed && store.exists(frame_path(kExtract + "/frame_features", f)))) todo.push_back(f);
  }
  Progress progress("extract " + seq.name(), seq.size());
  progress.advance(seq.size() - todo.size());
  // Batches bound memory: only batch_frames scans and their keypoints are alive at once.
  const std::size_t batch = stage.batch_frames;
  for (std::size_t b = 0; b < todo.size(); b += batch) {
    const std::size_t e = std::min(todo.size(), b + batch);
    std::vector<FrameOutput> outs(e - b);
    tbb::parallel_for(b, e, [&](std::size_t i) {
      outs[i - b] = process_frame(seq, todo[i], config, names);
      progress.advance();
    });
    for (std::size_t i = b; i < e; ++i) {
      const std::size_t f = todo[i];
      auto& o = outs[i - b];
      store.write(frame_path(kExtract + "/keypoints", f), o.keypoints, keypoint_meta());
      store.set_attribute(frame_path(kExtract + "/keypoints", f), "has_times", std::int64_t{o.has_times ? 1 : 0});
      store.write(frame_path(kExtract + "/frame_stats", f), io::RowMatrixXd(o.stats), {"1|1|1|1|1|s", "none", ""});
      // Written last: its presence marks the frame as done for a resumed run.
      store.write(frame_path(kExtract + "/frame_features", f), io::RowMatrixXd(o.features), {"1", "sensor", ""});
    }
    store.flush();
  }
  progress.finish();

  // Assemble [N x D] per feature set and [N x 6] stats, then publish the group.
  io::RowMatrixXd stats(static_cast<Eigen::Index>(seq.size()), 6);
  std::vector<io::RowMatrixXd> feats;
  for (const auto& n : names) feats.emplace_back(static_cast<Eigen::Index>(seq.size()), registry.at(n).dimension);
  for (std::size_t f = 0; f < seq.size(); ++f) {
    const auto row = store.read_matrix(frame_path(kExtract + "/frame_features", f));
    stats.row(static_cast<Eigen::Index>(f)) = store.read_matrix(frame_path(kExtract + "/frame_stats", f)).row(0);
    Eigen::Index at = 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
      const Eigen::Index d = feats[k].cols();
      feats[k].row(static_cast<Eigen::Index>(f)) = row.block(0, at, 1, d);
      at += d;
    }
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    store.write(kExtract + "/features/" + names[k], feats[k], {"1", "sensor", registry.at(names[k]).description});
  }
  store.write(kExtract + "/stats", stats,
              {"points|keypoints|planar|ground|dropped_nonfinite|seconds", "none",
               "columns: input points, keypoints, planar keypoints, ground points, non-finite dropped, seconds"});
  store.remove(kExtract + "/frame_features");
  store.remove(kExtract + "/frame_stats");
  store.set_attribute(kExtract, "frames", static_cast<std::int64_t>(seq.size()));
  store.commit_group(kExtract);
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
