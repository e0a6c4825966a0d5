// odometry: keypoints -> poses, one task per sequence (frames in order within it).
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/store.hpp"
#include "debias/odometry/drive_check.hpp"
#include "debias/odometry/lidar_odometry.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
#include "debias/pipeline/stop.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

// What the self-calibration learned, for inspection (laser_calibration on and lasers known).
void write_laser_errors(io::H5Store& result, const odometry::LidarOdometry& odom) {
  const auto& errors = odom.laser_errors();
  if (errors.empty()) return;
  io::RowMatrixXd m(static_cast<Eigen::Index>(errors.size()), 2);
  for (std::size_t l = 0; l < errors.size(); ++l)
    m.row(static_cast<Eigen::Index>(l)) << errors[l].elevation, errors[l].range;
  result.write(kOdometry + "/laser_calibration", m,
               {"rad|m", "sensor",
                "per laser (ring from the bottom): elevation error (the beam leaves this much above where it is "
                "reported), range error (added to its ranges); learned by stages.odometry.laser_calibration"});
}

void odometry_sequence(const StageContext& ctx, const SequenceSource& seq) {
  const Job& job = ctx.job;
  const std::string hash = job.hash("odometry", seq.name());
  const fs::path in = stage_file(job, seq.name(), kExtract), out = stage_file(job, seq.name(), kOdometry);
  Inputs inputs;
  inputs.add_file("extract", in, kExtract, "run `debias extract` first");
  if (!ctx.options.force && is_current(out, kOdometry, stage_key(hash, inputs))) {
    spdlog::info("odometry {}: complete for this job, skipped", seq.name());
    return;
  }
  const io::H5Store store(in, io::H5Store::Mode::kRead);
  if (!store.is_complete(kExtract, job.hash("extract", seq.name()))) {
    throw InputError("odometry " + seq.name() + ": " + store.path().string() +
                     " has no complete extract stage for this job; run `debias extract` first");
  }
  const std::size_t n = seq.size();
  odometry::LidarOdometry odom(job.odometry);
  geometry::Trajectory poses;
  io::RowMatrixXd velocity(static_cast<Eigen::Index>(n), 6), stats(static_cast<Eigen::Index>(n), 10);
  std::size_t fallbacks = 0, degenerate = 0, retried = 0, suspect = 0, velocity_resolved = 0;
  Progress progress("odometry " + seq.name(), n);
  for (std::size_t f = 0; f < n; ++f) {
    stop_point("odometry " + seq.name() + " frame " + std::to_string(f) + " (the odometry restarts from frame 0)");
    const odometry::FrameResult r = odom.register_frame(read_keypoints(store, f), seq.times()[f]);
    if (!r.warning.empty()) spdlog::warn("odometry {} frame {}: {}", seq.name(), f, r.warning);
    poses.push_back(r.T_w_s);
    const auto row = static_cast<Eigen::Index>(f);
    velocity.row(row) = r.velocity.transpose();
    stats.row(row) << r.iterations, static_cast<double>(r.matches), static_cast<double>(r.keypoints), r.inlier_fraction,
        r.final_cost, r.seconds, r.min_eigenvalue, r.fallback ? 1.0 : 0.0, r.gate, r.degeneracy;
    fallbacks += r.fallback ? 1 : 0;
    degenerate += r.degenerate ? 1 : 0;
    retried += r.retried ? 1 : 0;
    suspect += r.suspect ? 1 : 0;
    velocity_resolved += r.velocity_resolved ? 1 : 0;
    progress.advance();
  }
  progress.finish();
  const std::string lost = odometry::lost_drive_warning(
      seq.name(), odometry::median_inlier_fraction(std::vector<double>(stats.col(3).begin(), stats.col(3).end())));
  if (!lost.empty()) spdlog::warn("odometry {}: {}", seq.name(), lost);
  io::H5Store result = begin_stage_file(out, kOdometry, "odometry", hash, inputs);
  result.write(kOdometry + "/poses", poses,
               {"m", "world<-velodyne", "T_w_s: maps velodyne points of frame k into the world (frame 0)"});
  result.write(kOdometry + "/velocity", velocity, {"m/s|rad/s", "body", "varpi = [nu; omega] (STEAM)"});
  result.write(kOdometry + "/stats", stats,
               {"1|1|1|1|1|s|1|1|m|1", "none",
                "columns: iterations, matches, keypoints, inlier_fraction, final_cost, seconds, "
                "min_information_eigenvalue, fallback, gate, relative_degeneracy"});
  result.set_attribute(kOdometry, "fallbacks", static_cast<std::int64_t>(fallbacks));
  result.set_attribute(kOdometry, "degenerate_frames", static_cast<std::int64_t>(degenerate));
  result.set_attribute(kOdometry, "retried_frames", static_cast<std::int64_t>(retried));
  result.set_attribute(kOdometry, "suspect_frames", static_cast<std::int64_t>(suspect));
  result.set_attribute(kOdometry, "velocity_resolved_frames", static_cast<std::int64_t>(velocity_resolved));
  result.set_attribute(kOdometry, "seconds", progress.seconds());
  write_laser_errors(result, odom);
  publish_stage_file(result, kOdometry, job, seq.name());
  write_trajectory_files(job.output / "poses" / "odometry", seq, poses);
  spdlog::info(
      "odometry {}: {} frames, {:.1f} frames/s, {} fallbacks, {} degenerate, {} solved again from the wide "
      "gate, {} suspect, {} with the scan's own deskew velocity",
      seq.name(), n, progress.rate(), fallbacks, degenerate, retried, suspect, velocity_resolved);
}

}  // namespace

void run_odometry(const StageContext& ctx) {
  const auto seqs = ctx.selected();
  // Sequences are independent; frames within one are sequential by nature.
  tbb::parallel_for(std::size_t{0}, seqs.size(), [&](std::size_t i) { odometry_sequence(ctx, *seqs[i]); });
}

}  // namespace debias::pipeline
