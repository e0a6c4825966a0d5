// A simulated drive mapped along its ground truth is sharper than along a drifting trajectory.
#include <gtest/gtest.h>

#include "debias/map/build.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

using namespace debias;

namespace {

// Odometry-like drift: each frame-to-frame motion is off by a small constant error, so pose k
// is off by k of them composed (pitch and yaw 0.3 deg, 4 cm vertical a frame).
geometry::Trajectory drift(const geometry::Trajectory& gt) {
  geometry::Vec6 xi;
  xi << 0.0, 0.0, 0.04, 0.0, 0.3 * M_PI / 180.0, 0.3 * M_PI / 180.0;
  const geometry::Mat4 E = geometry::se3_exp(xi);
  geometry::Trajectory out = {gt[0]};
  for (std::size_t k = 1; k < gt.size(); ++k) out.push_back(out.back() * (gt[k - 1].inverse() * gt[k]) * E);
  return out;
}

}  // namespace

TEST(SimMap, GroundTruthMapIsSharperThanADriftingOne) {
  sim::PathConfig pc;
  pc.kind = sim::PathKind::kStraight;
  pc.length = 6.0;  // 7 frames at 1 m
  const auto traj = sim::builtin_path(pc);
  sim::SimConfig c;
  c.sensor.azimuth_steps = 600;
  const sim::Simulator s(c, traj.T_w_s, traj.times);
  const std::size_t frames = std::min<std::size_t>(6, s.size());

  map::BuildConfig bc;
  bc.map.resolution = 0.2;
  bc.map.max_range = 30.0;
  bc.map.min_range = 2.5;
  bc.entropy.max_queries = 20000;
  const map::FrameLoader load = [&](std::size_t k) {
    const io::Scan scan = s.frame(k);
    std::vector<Eigen::Vector3f> pts;
    pts.reserve(scan.size());
    for (const auto& p : scan.points) pts.emplace_back(p.x, p.y, p.z);
    return pts;
  };
  auto maps = map::build_maps(bc, frames, load, {{"gt", traj.T_w_s}, {"drift", drift(traj.T_w_s)}});
  ASSERT_EQ(maps.size(), 2u);
  for (auto& m : maps) map::evaluate(m, bc.entropy);
  const auto& gt = maps[0].quality;
  const auto& dr = maps[1].quality;
  std::printf("gt H=%.3f mv=%.3f ins=%.2fs ent=%.2fs pts=%zu / drift H=%.3f mv=%.3f\n", gt.entropy.mean_entropy,
              gt.stats.multi_view_fraction, gt.insert_seconds, gt.entropy_seconds, gt.cloud_points,
              dr.entropy.mean_entropy, dr.stats.multi_view_fraction);
  EXPECT_EQ(gt.stats.frames, frames);
  EXPECT_EQ(gt.cloud_points, dr.cloud_points);  // the same points, only moved
  EXPECT_GT(gt.entropy.used, gt.entropy.queries / 2);
  // Sharper map: lower entropy, more voxels seen from several frames.
  EXPECT_LT(gt.entropy.mean_entropy, dr.entropy.mean_entropy - 0.2)
      << "gt " << gt.entropy.mean_entropy << " drift " << dr.entropy.mean_entropy;
  EXPECT_GT(gt.stats.multi_view_fraction, dr.stats.multi_view_fraction + 0.05)
      << "gt " << gt.stats.multi_view_fraction << " drift " << dr.stats.multi_view_fraction;
}

TEST(SimMap, TooShortTrajectoryIsRejected) {
  map::BuildConfig bc;
  const map::FrameLoader load = [](std::size_t) { return std::vector<Eigen::Vector3f>{}; };
  EXPECT_THROW(map::build_maps(bc, 3, load, {{"odometry", geometry::Trajectory(2, geometry::Mat4::Identity())}}),
               std::invalid_argument);
}
