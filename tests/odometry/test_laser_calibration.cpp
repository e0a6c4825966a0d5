// The per-laser self-calibration (laser_calibration.hpp): its normal equations recover known
// elevation and range errors from exact residuals, and on a simulated drive with the calibration
// bias alone it learns the simulator's errors and drifts less than the odometry without it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>

#include "debias/cloud/extract.hpp"
#include "debias/odometry/laser_calibration.hpp"
#include "debias/odometry/lidar_odometry.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

namespace debias::odometry {
namespace {

using namespace geometry;

Vec3 direction(double elevation, double azimuth) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

// Where a ray from the sensor at the origin meets the plane n.x = d (nullopt when it does not).
std::optional<double> ray_to_plane(const Vec3& dir, const Vec3& n, double d) {
  const double dn = dir.dot(n);
  if (std::abs(dn) < 1e-6) return std::nullopt;
  const double t = d / dn;
  if (t <= 1.0 || t > 80.0) return std::nullopt;
  return t;
}

TEST(LaserCalibration, RecoversElevationAndRangeErrorsFromExactResiduals) {
  // Four lasers looking down at the ground (z = -1.7) and across at walls (|y| = 3): a beam
  // leaves at elevation theta + dtheta, the point is reported along theta at range + dr. Each
  // reported point is matched to the true point on its plane (identity pose, static scan).
  const std::vector<double> elevation = {-0.30, -0.20, -0.12, -0.06};
  const std::vector<LaserError> truth = {{0.003, 0.02}, {-0.002, -0.01}, {0.001, 0.015}, {-0.0025, 0.0}};
  const std::vector<std::pair<Vec3, double>> planes = {
      {Vec3::UnitZ(), -1.7}, {Vec3::UnitY(), 3.0}, {-Vec3::UnitY(), 3.0}};
  std::vector<Sample> samples;
  std::vector<Correspondence> matches;
  for (std::size_t l = 0; l < elevation.size(); ++l) {
    for (int a = 0; a < 360; ++a) {
      const double azimuth = a * std::numbers::pi / 180.0;
      const Vec3 beam = direction(elevation[l] + truth[l].elevation, azimuth);
      // The nearest plane the true beam hits.
      double best = 1e9;
      Vec3 normal;
      for (const auto& [n, d] : planes) {
        const auto t = ray_to_plane(beam, n, d);
        if (t && *t < best) best = *t, normal = n;
      }
      if (best > 1e8) continue;
      Sample s;
      s.p = (best + truth[l].range) * direction(elevation[l], azimuth);
      s.n = normal;
      s.planar = true;
      s.laser = static_cast<std::uint16_t>(l);
      Correspondence c;
      c.p = s.p;
      c.q = best * beam;
      c.n = normal;
      c.planar = true;
      c.sample = samples.size();
      samples.push_back(s);
      matches.push_back(c);
    }
  }
  OdometryConfig config;
  config.laser_calibration_elevation_sigma = 1.0;  // a prior too weak to matter
  config.laser_calibration_range_sigma = 10.0;
  LaserCalibration calibration(config);
  calibration.add_frame(samples, matches, Mat4::Identity(), Vec6::Zero(), false, 10.0);
  calibration.update();
  ASSERT_EQ(calibration.errors().size(), truth.size());
  for (std::size_t l = 0; l < truth.size(); ++l) {
    // First order in the errors: a few percent of them.
    EXPECT_NEAR(calibration.errors()[l].elevation, truth[l].elevation, 2e-4) << "laser " << l;
    EXPECT_NEAR(calibration.errors()[l].range, truth[l].range, 2e-3) << "laser " << l;
  }
  // The correction undoes the error: the corrected point lies on its plane.
  for (std::size_t i = 0; i < samples.size(); i += 97) {
    const Vec3 p = calibration.corrected(samples[i].p, samples[i].laser);
    EXPECT_LT(std::abs(matches[i].n.dot(p - matches[i].q)), 2e-3) << "sample " << i;
  }
  EXPECT_EQ(calibration.corrected(samples[0].p, cloud::kUnknownLaser), samples[0].p);
}

struct CalibrationDrive {
  std::vector<cloud::KeypointCloud> keypoints;
  std::vector<double> times;
  Trajectory truth;
  sim::LaserCalibration errors;
  std::vector<double> elevation;  ///< nominal, per laser counted from the bottom as Keypoint::laser
};

const CalibrationDrive& calibration_drive() {
  static const CalibrationDrive drive = [] {
    sim::PathConfig path;
    path.length = 160.0;
    path.speed = 10.0;
    const sim::SimTrajectory traj = sim::builtin_path(path);
    sim::SimConfig config;
    config.seed = 11;
    config.sensor.azimuth_steps = 1000;  // half the HDL-64E's columns: a faster test, same rings
    config.biases.calibration.enabled = true;
    config.biases.calibration.elevation_sigma_deg = 0.3;  // twice the default: a clear signal
    const sim::Simulator simulator(config, traj.T_w_s, traj.times);
    std::vector<io::Scan> scans;
    for (std::size_t k = 0; k < simulator.size(); ++k) scans.push_back(simulator.frame(k));
    cloud::ExtractionConfig ec;
    ec.set_thresholds(cloud::choose_thresholds(scans, 0.05, ec));
    CalibrationDrive d;
    for (const auto& scan : scans) d.keypoints.push_back(cloud::extract_keypoints_parallel(scan, ec));
    d.times = traj.times;
    d.truth = traj.T_w_s;
    // The simulator lists its lasers highest first.
    const sim::LaserCalibration& c = simulator.calibration();
    const std::vector<double> table = sim::laser_table(config.sensor).elevation_rad;
    d.errors.d_elevation_rad.assign(c.d_elevation_rad.rbegin(), c.d_elevation_rad.rend());
    d.errors.d_range.assign(c.d_range.rbegin(), c.d_range.rend());
    d.elevation.assign(table.rbegin(), table.rend());
    return d;
  }();
  return drive;
}

struct DriveResult {
  double end_height_error = 0.0;  ///< [m] |z| of the end point's error, in the first frame
  std::vector<LaserError> learned;
};

// The drive's odometry, its keypoints corrected by `errors` (learned on other data) from the start.
DriveResult drive_with(const OdometryConfig& config, const std::vector<LaserError>& errors = {}) {
  const CalibrationDrive& d = calibration_drive();
  LidarOdometry odometry(config);
  if (!errors.empty()) odometry.set_laser_errors(errors);
  Mat4 last = Mat4::Identity();
  for (std::size_t k = 0; k < d.keypoints.size(); ++k) last = odometry.register_frame(d.keypoints[k], d.times[k]).T_w_s;
  const Mat4 truth = se3_inverse(d.truth.front()) * d.truth.back();
  return {std::abs(truth(2, 3) - last(2, 3)), odometry.laser_errors()};
}

// How far a laser's error lifts its return off level ground 1.73 m below the sensor (metres).
double ground_lift(double elevation, const LaserError& e) {
  const double rho = 1.73 / std::sin(-elevation);
  return rho * e.elevation * std::cos(elevation) - e.range * std::sin(elevation);
}

TEST(LaserCalibration, SimulatedDriveLearnsHowTheLasersLiftTheGround) {
  const CalibrationDrive& d = calibration_drive();
  ASSERT_FALSE(d.keypoints.empty());
  ASSERT_NE(d.keypoints.front().points.front().laser, cloud::kUnknownLaser);
  OdometryConfig uncalibrated;
  uncalibrated.laser_calibration = false;  // said, whatever the default
  const DriveResult plain = drive_with(uncalibrated);
  EXPECT_TRUE(plain.learned.empty());
  OdometryConfig config;
  config.laser_calibration = true;
  const DriveResult calibrated = drive_with(config);
  ASSERT_EQ(calibrated.learned.size(), d.elevation.size());
  // On the ground a laser's elevation and range errors act together (its ring is lifted); what
  // the odometry can learn is how the rings' lifts differ (a shared one looks like a pose), so
  // compare them with their means removed, over the lasers that see the road between 6 and 40 m.
  // Closer, the rings lie within about 10 cm of each other and the normals of the keypoints,
  // computed across them, are tilted by the very lifts to be learned: there it learns little.
  std::vector<std::pair<double, double>> lifts;
  for (std::size_t l = 0; l < d.elevation.size(); ++l) {
    if (d.elevation[l] >= 0.0) continue;
    const double road = 1.73 / std::sin(-d.elevation[l]);
    if (road < 6.0 || road > 40.0) continue;
    const LaserError truth{d.errors.d_elevation_rad[l], d.errors.d_range[l]};
    lifts.emplace_back(ground_lift(d.elevation[l], truth), ground_lift(d.elevation[l], calibrated.learned[l]));
  }
  ASSERT_GT(lifts.size(), 25U);
  double mx = 0.0, my = 0.0;
  for (const auto& [x, y] : lifts)
    mx += x / static_cast<double>(lifts.size()), my += y / static_cast<double>(lifts.size());
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (const auto& [x, y] : lifts) sxy += (x - mx) * (y - my), sxx += (x - mx) * (x - mx), syy += (y - my) * (y - my);
  // Measured: 0.80 (0.73 with the closer rings too); an estimator that learned nothing gives
  // about 0 +- 0.2 over these 34 lasers.
  EXPECT_GT(sxy / std::sqrt(sxx * syy), 0.7) << "learned ground lifts against the simulator's";
  // Measured: 1.41 m without, 1.21 m with (a straight canyon, twice the default elevation errors;
  // the part all lasers share tilts the pose and is not learned).
  EXPECT_LT(calibrated.end_height_error, 0.95 * plain.end_height_error)
      << "end-point height error " << calibrated.end_height_error << " m with, " << plain.end_height_error
      << " m without";
}

// The correlation of the learned ground lifts with the simulator's over the lasers that see the
// road between 6 and 40 m; with their means removed or kept.
double lift_correlation(const std::vector<LaserError>& learned, bool remove_means) {
  const CalibrationDrive& d = calibration_drive();
  std::vector<std::pair<double, double>> lifts;
  for (std::size_t l = 0; l < d.elevation.size() && l < learned.size(); ++l) {
    if (d.elevation[l] >= 0.0) continue;
    const double road = 1.73 / std::sin(-d.elevation[l]);
    if (road < 6.0 || road > 40.0) continue;
    const LaserError truth{d.errors.d_elevation_rad[l], d.errors.d_range[l]};
    lifts.emplace_back(ground_lift(d.elevation[l], truth), ground_lift(d.elevation[l], learned[l]));
  }
  double mx = 0.0, my = 0.0;
  if (remove_means) {
    for (const auto& [x, y] : lifts)
      mx += x / static_cast<double>(lifts.size()), my += y / static_cast<double>(lifts.size());
  }
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (const auto& [x, y] : lifts) sxy += (x - mx) * (y - my), sxx += (x - mx) * (x - mx), syy += (y - my) * (y - my);
  return sxy / std::sqrt(sxx * syy);
}

TEST(LaserCalibration, AtTheTruePosesTheSharedLiftIsLearnedTooAndTheOdometryDriftsLess) {
  const CalibrationDrive& d = calibration_drive();
  OdometryConfig config;
  LidarOdometry observer(config);
  for (std::size_t k = 0; k < d.keypoints.size(); ++k)
    observer.observe_at_pose(d.keypoints[k], d.truth[k], {.gate = 0.5});
  LaserCalibration learned(config);
  learned.add_equations(observer.laser_calibration().equations());
  learned.update();
  ASSERT_EQ(learned.errors().size(), d.elevation.size());
  // At a known pose nothing absorbs what the lasers share: the lifts themselves are learned, not
  // only how they differ (the self-calibration above cannot). Measured: 0.75 kept, 0.80 removed;
  // an estimator that learned nothing gives about 0 +- 0.2.
  EXPECT_GT(lift_correlation(learned.errors(), false), 0.65) << "learned ground lifts (means kept)";
  EXPECT_GT(lift_correlation(learned.errors(), true), 0.7) << "learned ground lifts (means removed)";
  // The odometry of the drive with that calibration: the end point's height error falls far more
  // than with the self-calibration (measured 1.41 -> 0.54 m; self-calibration 1.21 m). A known answer of the mechanism
  // on one drive; the calibrate stage learns on other drives than the one it corrects.
  const DriveResult plain = drive_with(config);
  const double height_error = drive_with(config, learned.errors()).end_height_error;
  EXPECT_LT(height_error, 0.5 * plain.end_height_error)
      << "end-point height error " << height_error << " m with, " << plain.end_height_error << " m without";
}

TEST(LaserCalibration, KeypointsNearerThanMinRangeTeachNoLaserAndTheFarLiftsStillHelp) {
  // calibrate.min_range: on the suite's almost ideal sensor the lowest rings' near ground taught
  // them +5 mrad and -9 cm (results/suite/calibration.md); left out, a ring whose returns all lie
  // nearer keeps the prior's zero, and the farther rings, whose lifts grow with range, still
  // take the drift down.
  const CalibrationDrive& d = calibration_drive();
  OdometryConfig config;
  LidarOdometry observer(config);
  const double min_range = 8.0;
  for (std::size_t k = 0; k < d.keypoints.size(); ++k)
    observer.observe_at_pose(d.keypoints[k], d.truth[k], {.gate = 0.5, .min_range = min_range});
  LaserCalibration learned(config);
  learned.add_equations(observer.laser_calibration().equations());
  learned.update();
  ASSERT_EQ(learned.errors().size(), d.elevation.size());
  int near_rings = 0, far_learned = 0;
  for (std::size_t l = 0; l < d.elevation.size(); ++l) {
    const double ground_range = 1.73 / std::tan(-d.elevation[l]);
    if (d.elevation[l] < 0 && ground_range < 0.8 * min_range) {
      ++near_rings;
      EXPECT_EQ(learned.errors()[l].elevation, 0.0) << "ring " << l << " meets the ground at " << ground_range << " m";
    } else if (d.elevation[l] < 0 && ground_range < 40.0) {
      far_learned += learned.errors()[l].elevation != 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(near_rings, 10);
  EXPECT_GT(far_learned, 10);
  const DriveResult plain = drive_with(config);
  const double height_error = drive_with(config, learned.errors()).end_height_error;
  // Measured: 1.41 -> 0.33 m (0.54 m with the near keypoints, the test above).
  EXPECT_LT(height_error, 0.4 * plain.end_height_error)
      << "end-point height error " << height_error << " m with, " << plain.end_height_error << " m without";
}

TEST(LaserCalibration, MapPlanesAtTheTruePosesStillLearnTheLifts) {
  // calibrate.plane_radius: each keypoint compared with the plane of the map's points around its
  // match (earlier frames, other rings) instead of its own normal. A wrong fit (a normal not the
  // least-variance axis, a centroid off the plane) would teach noise; on this drive it learns
  // the lifts and takes the drift down, though less than the keypoints' own normals (measured:
  // lift correlation 0.49 against 0.55, end height error 1.41 -> 0.51 m against 0.33 m). Over
  // the suite it learns the elevation errors closer to the simulator's but fails two
  // configurations' do-no-harm checks, so it is off (results/suite/calibration.md, session 19).
  const CalibrationDrive& d = calibration_drive();
  OdometryConfig config;
  LidarOdometry observer(config);
  for (std::size_t k = 0; k < d.keypoints.size(); ++k)
    observer.observe_at_pose(d.keypoints[k], d.truth[k], {.gate = 0.5, .min_range = 8.0, .plane_radius = 0.5});
  LaserCalibration learned(config);
  learned.add_equations(observer.laser_calibration().equations());
  learned.update();
  ASSERT_EQ(learned.errors().size(), d.elevation.size());
  EXPECT_GT(lift_correlation(learned.errors(), false), 0.35) << "learned ground lifts (means kept)";
  const DriveResult plain = drive_with(config);
  const double height_error = drive_with(config, learned.errors()).end_height_error;
  EXPECT_LT(height_error, 0.5 * plain.end_height_error)
      << "end-point height error " << height_error << " m with, " << plain.end_height_error << " m without";
}

}  // namespace
}  // namespace debias::odometry
