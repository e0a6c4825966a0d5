// A drive through the simulator's procedural street with an ideal sensor (2 cm range noise, no
// bias) whose attitude jitters from frame to frame, as the KITTI ground truth the simulated
// benchmarks drive along does (about 0.2 degrees per frame in pitch and roll). Keypoints come
// from the extract stage's code. With point-to-point terms on the non-planar keypoints the
// estimate stuck to the previous scans' ring pattern and followed only part of the jitter
// (per-frame rotation error about 0.1 degree, see results/odometry/summary.md); the planar terms
// alone follow it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "debias/cloud/extract.hpp"
#include "debias/odometry/drive_check.hpp"
#include "debias/odometry/lidar_odometry.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

namespace debias::odometry {
namespace {

using namespace geometry;

struct JitterDrive {
  std::vector<cloud::KeypointCloud> keypoints;
  std::vector<double> times;
  Trajectory truth;
};

const JitterDrive& jitter_drive() {
  static const JitterDrive drive = [] {
    sim::PathConfig path;
    path.length = 40.0;
    path.speed = 8.0;
    sim::SimTrajectory traj = sim::builtin_path(path);
    traj.T_w_s.resize(12);
    traj.times.resize(12);
    std::mt19937 rng(7);
    std::normal_distribution<double> jitter(0.0, 0.003);  // rad, roll and pitch
    for (std::size_t k = 1; k < traj.T_w_s.size(); ++k) {
      Vec6 xi = Vec6::Zero();
      xi(3) = jitter(rng);
      xi(4) = jitter(rng);
      traj.T_w_s[k] = traj.T_w_s[k] * se3_exp(xi);
    }
    sim::SimConfig config;
    config.seed = 3;
    config.sensor.azimuth_steps = 1000;  // half the HDL-64E's columns: a faster test, same rings
    const sim::Simulator simulator(config, traj.T_w_s, traj.times);
    std::vector<io::Scan> scans;
    for (std::size_t k = 0; k < simulator.size(); ++k) scans.push_back(simulator.frame(k));
    cloud::ExtractionConfig ec;
    ec.set_thresholds(cloud::choose_thresholds(scans, 0.05, ec));
    JitterDrive d;
    for (const auto& scan : scans) d.keypoints.push_back(cloud::extract_keypoints(scan, ec));
    d.times = traj.times;
    d.truth = traj.T_w_s;
    return d;
  }();
  return drive;
}

// Mean per-frame relative rotation error (degrees) over frames 2.. of the drive.
double mean_rotation_error_deg(const OdometryConfig& config) {
  const JitterDrive& d = jitter_drive();
  LidarOdometry odo(config);
  Trajectory est;
  for (std::size_t k = 0; k < d.keypoints.size(); ++k) {
    const FrameResult r = odo.register_frame(d.keypoints[k], d.times[k]);
    EXPECT_FALSE(r.fallback) << r.warning;
    est.push_back(r.T_w_s);
  }
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 2; k < est.size(); ++k) {
    const Mat4 rel_gt = se3_inverse(d.truth[k]) * d.truth[k - 1];
    const Mat4 rel = se3_inverse(est[k]) * est[k - 1];
    sum += rotation_angle(rel_gt * se3_inverse(rel)) * 180.0 / M_PI;
    ++n;
  }
  return sum / n;
}

TEST(Odometry, SimulatedDriveFollowsAttitudeJitter) {
  // Measured: 0.150 deg with the defaults, 0.202 deg with the point-to-point terms. The jitter
  // here (white, 0.17 deg per axis) is harsher than KITTI's, so neither is small.
  const double planar_only = mean_rotation_error_deg(OdometryConfig{});
  EXPECT_LT(planar_only, 0.17);
  OdometryConfig with_points;
  with_points.use_nonplanar = true;
  EXPECT_GT(mean_rotation_error_deg(with_points), planar_only + 0.03);
}

// A drive the odometry follows is not flagged as lost by the drive-level check.
TEST(Odometry, SimulatedDriveIsNotFlaggedAsLost) {
  const JitterDrive& d = jitter_drive();
  LidarOdometry odo{OdometryConfig{}};
  std::vector<double> inliers;
  for (std::size_t k = 0; k < d.keypoints.size(); ++k)
    inliers.push_back(odo.register_frame(d.keypoints[k], d.times[k]).inlier_fraction);
  const double median = median_inlier_fraction(inliers);
  EXPECT_GE(median, kLostInlierFraction);
  EXPECT_TRUE(lost_drive_warning("jitter", median).empty());
}

}  // namespace
}  // namespace debias::odometry
