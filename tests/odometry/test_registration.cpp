// Registration on a real pair (gicp-pair), a synthetic straight drive in a box world (discrete
// and continuous time), solver agreement (Gauss-Newton vs Ceres), thread-count independence and
// the fallback paths.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <fstream>

#include "debias/base/error.hpp"
#include "debias/odometry/lidar_odometry.hpp"
#include "shared_data.hpp"
#include "test_support.hpp"

namespace debias::odometry {
namespace {

using namespace geometry;
const std::filesystem::path kData = DEBIAS_DATA_DIR;

double rad2deg(double r) { return r * 180.0 / M_PI; }

Mat4 read_matrix4(const std::filesystem::path& path) {
  std::ifstream in(path);
  Mat4 T;
  for (int i = 0; i < 16; ++i) in >> T(i / 4, i % 4);
  EXPECT_TRUE(in) << path;
  return T;
}

struct GicpPair {
  cloud::KeypointCloud target, source;
  Mat4 T_target_source;
};
const GicpPair& gicp_pair() {
  static const GicpPair pair = [] {
    GicpPair p;
    const auto dir = kData / "gicp-pair";
    p.target = test::simple_keypoints(test::read_ply_xyz(dir / "small_gicp_target.ply"), 0.5);
    p.source = test::simple_keypoints(test::read_ply_xyz(dir / "small_gicp_source.ply"), 0.5);
    p.T_target_source = read_matrix4(dir / "small_gicp_T_target_source.txt");
    return p;
  }();
  return pair;
}

FrameResult register_pair(const OdometryConfig& config) {
  LidarOdometry odo(config);
  const auto& pair = gicp_pair();
  odo.register_frame(pair.target, 0.0);
  return odo.register_frame(pair.source, 0.1);
}

OdometryConfig pair_config() {
  OdometryConfig c;
  c.voxel_size = 0.5;  // HDL-32E indoor/outdoor pair: a finer map than KITTI's default
  // The test's own keypoints (voxel-downsampled, PCA normals) leave few planar ones here; with
  // the planar terms alone the answer is 0.204 deg from the reference pose (itself a GICP
  // estimate), with the point-to-point terms too 0.198 deg.
  c.use_nonplanar = true;
  return c;
}

TEST(Registration, GicpPairRecoversRelativePose) {
  DEBIAS_REQUIRE_SHARED_DATA("gicp-pair");
  const FrameResult r = register_pair(pair_config());
  const auto& pair = gicp_pair();
  ASSERT_FALSE(r.fallback) << r.warning;
  const Mat4 err = se3_inverse(pair.T_target_source) * r.T_w_s;
  EXPECT_LT(err.block(0, 3, 3, 1).norm(), 0.05);
  EXPECT_LT(rad2deg(rotation_angle(err)), 0.2);
  EXPECT_GT(r.matches, 1000U);
  EXPECT_GT(r.min_eigenvalue, 0.0);
  EXPECT_TRUE(r.T_w_s.allFinite());
}

TEST(Registration, CeresAndGaussNewtonAgree) {
  DEBIAS_REQUIRE_SHARED_DATA("gicp-pair");
  OdometryConfig c = pair_config();
  // Ceres re-matches every outer iteration; give Gauss-Newton the same schedule.
  c.rematch_translation = 0.0;
  c.rematch_rotation = 0.0;
  const FrameResult gn = register_pair(c);
  c.solver = SolverKind::kCeres;
  const FrameResult ce = register_pair(c);
  ASSERT_FALSE(ce.fallback);
  const Mat4 d = se3_inverse(gn.T_w_s) * ce.T_w_s;
  EXPECT_LT(d.block(0, 3, 3, 1).norm(), 2e-3);
  EXPECT_LT(rad2deg(rotation_angle(d)), 0.02);
  // The two solvers stop at slightly different points of the same cost.
  EXPECT_NEAR(gn.final_cost, ce.final_cost, 1e-2 * std::abs(gn.final_cost));
}

TEST(Registration, KeepingMatchesAfterSmallStepsKeepsThePose) {
  DEBIAS_REQUIRE_SHARED_DATA("gicp-pair");
  OdometryConfig c = pair_config();
  const FrameResult skip = register_pair(c);
  c.rematch_translation = 0.0;
  c.rematch_rotation = 0.0;
  const FrameResult every = register_pair(c);
  const auto& pair = gicp_pair();
  for (const FrameResult* r : {&skip, &every}) {
    ASSERT_FALSE(r->fallback) << r->warning;
    const Mat4 err = se3_inverse(pair.T_target_source) * r->T_w_s;
    EXPECT_LT(err.block(0, 3, 3, 1).norm(), 0.05);
    EXPECT_LT(rad2deg(rotation_angle(err)), 0.2);
  }
  // Measured: kept matches 7.5 mm / 0.186 deg from the reference in 6 iterations, re-matching
  // every iteration 8.2 mm / 0.198 deg in 8; the two answers 3.1 mm / 0.020 deg apart.
  const Mat4 d = se3_inverse(every.T_w_s) * skip.T_w_s;
  EXPECT_GT(d.block(0, 3, 3, 1).norm(), 0.0);  // the option does something
  EXPECT_LT(d.block(0, 3, 3, 1).norm(), 5e-3);
  EXPECT_LT(rad2deg(rotation_angle(d)), 0.03);
  EXPECT_LE(skip.iterations, every.iterations);
  EXPECT_NEAR(skip.final_cost, every.final_cost, 1e-2 * std::abs(every.final_cost));
}

TEST(Registration, ThreadCountDoesNotChangeTheResult) {
  DEBIAS_REQUIRE_SHARED_DATA("gicp-pair");
  OdometryConfig c = pair_config();
  c.block_size = 256;
  FrameResult one, many;
  tbb::task_arena(1).execute([&] { one = register_pair(c); });
  tbb::task_arena(4).execute([&] { many = register_pair(c); });
  EXPECT_EQ(one.T_w_s, many.T_w_s);  // bitwise
  EXPECT_EQ(one.final_cost, many.final_cost);
  EXPECT_EQ(one.iterations, many.iterations);
}

// A straight drive (10 m/s unless told) through the box world, frames every 0.1 s; the odometry
// starts, as always, from standing still.
void straight_drive(bool distorted, bool continuous, double tol_t, double tol_r, double speed = 10.0,
                    OdometryConfig c = {}) {
  c.continuous_time = continuous;
  // Exact synthetic data: converge tightly so the check measures the estimator, not the stopping
  // rule (the default 1 mm stopping step leaves ~2 mm per frame here).
  c.convergence_translation = 1e-4;
  c.convergence_rotation = 1e-5;
  LidarOdometry odo(c);
  Vec6 w = Vec6::Zero();
  w(0) = -speed;  // STEAM body velocity for forward motion
  w(5) = -0.05;   // a gentle left curve
  const double dt = 0.1;
  Mat4 T_k0 = Mat4::Identity();
  for (int k = 0; k < 8; ++k) {
    const Mat4 T_w_s = se3_inverse(T_k0);
    const auto scan = test::box_world_scan(T_w_s, distorted ? dt : 0.0, w, 360);
    const FrameResult r = odo.register_frame(scan, k * dt);
    ASSERT_FALSE(r.fallback) << r.warning;
    const Mat4 err = se3_inverse(T_w_s) * r.T_w_s;
    EXPECT_LT(err.block(0, 3, 3, 1).norm(), tol_t) << "frame " << k;
    EXPECT_LT(rad2deg(rotation_angle(err)), tol_r) << "frame " << k;
    if (k >= 2) {
      EXPECT_LT((r.velocity - w).head<3>().norm(), 0.5) << "frame " << k;
    }
    T_k0 = se3_exp(dt * w) * T_k0;
  }
}

TEST(Odometry, SyntheticStraightDriveDiscrete) { straight_drive(false, false, 0.01, 0.05); }
TEST(Odometry, SyntheticDistortedDriveContinuousTime) { straight_drive(true, true, 0.02, 0.05); }
// The scan informing the velocity (the estimate before velocity_from_scan went off) and at
// walking and town speeds: fed back into the deskew within the solve, the pose-implied velocity
// made this drive diverge (a z velocity shear reads as a roll, 13 m off at frame 1).
TEST(Odometry, SyntheticDistortedDriveVelocityFromScan) {
  OdometryConfig c;
  c.velocity_from_scan = true;
  straight_drive(true, true, 0.02, 0.05, 10.0, c);
}
TEST(Odometry, SyntheticDistortedDriveSlow) {
  straight_drive(true, true, 0.02, 0.05, 2.0);
  straight_drive(true, true, 0.02, 0.05, 5.0);
}
// Frame 1 from standing still alone (the default) ends 2.7 m off: the 27-voxel search cannot
// reach 2.5 m. Trying moving guesses finds it.
TEST(Odometry, SyntheticDriveStartingAtHighwaySpeedWithSpeedGuesses) {
  OdometryConfig c;
  c.initial_speeds = {0.0, 5.0, 10.0, 20.0, 30.0};
  straight_drive(false, false, 0.02, 0.05, 25.0, c);
}

TEST(Odometry, FewKeypointsFallBackToThePriorWithoutNaN) {
  OdometryConfig c;
  LidarOdometry odo(c);
  const auto scan = test::box_world_scan(Mat4::Identity(), 0.0, Vec6::Zero(), 360);
  odo.register_frame(scan, 0.0);
  cloud::KeypointCloud few;
  few.points.assign(scan.points.begin(), scan.points.begin() + 10);
  const FrameResult r = odo.register_frame(few, 0.1);
  EXPECT_TRUE(r.fallback);
  EXPECT_FALSE(r.warning.empty());
  EXPECT_TRUE(r.T_w_s.allFinite());
  EXPECT_EQ(odo.fallbacks(), 1U);
  const FrameResult empty = odo.register_frame(cloud::KeypointCloud{}, 0.2);
  EXPECT_TRUE(empty.fallback);
  EXPECT_TRUE(empty.T_w_s.allFinite());
  // Back to normal input: registers again.
  const FrameResult back = odo.register_frame(scan, 0.3);
  EXPECT_FALSE(back.fallback) << back.warning;
  EXPECT_LT(back.T_w_s.block(0, 3, 3, 1).norm(), 0.05);
}

TEST(Registration, PairWithoutPlanesUsesPointTermsWithAWarning) {
  DEBIAS_REQUIRE_SHARED_DATA("gicp-pair");
  // Every keypoint non-planar (as in vegetation or an open field): the default planar-only cost
  // would have nothing to match, so the frame takes the point-to-point terms and says so.
  const auto strip = [](cloud::KeypointCloud kc) {
    for (auto& k : kc.points) k.flags = static_cast<std::uint8_t>(k.flags & ~cloud::kPlanar);
    return kc;
  };
  OdometryConfig c;
  c.voxel_size = 0.5;
  LidarOdometry odo(c);
  const auto& pair = gicp_pair();
  odo.register_frame(strip(pair.target), 0.0);
  const FrameResult r = odo.register_frame(strip(pair.source), 0.1);
  ASSERT_FALSE(r.fallback) << r.warning;
  EXPECT_NE(r.warning.find("planar keypoints"), std::string::npos) << r.warning;
  const Mat4 err = se3_inverse(pair.T_target_source) * r.T_w_s;
  EXPECT_LT(err.block(0, 3, 3, 1).norm(), 0.05);
  EXPECT_LT(rad2deg(rotation_angle(err)), 0.2);
}

TEST(Odometry, FingerprintSeesEveryChange) {
  // The odometry stage hash includes it, so a store is recomputed when a default changes.
  const OdometryConfig a;
  OdometryConfig b;
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
  b.use_nonplanar = !a.use_nonplanar;
  EXPECT_NE(a.fingerprint(), b.fingerprint());
  b = a;
  b.qc_rotation *= 1.0 + 1e-12;
  EXPECT_NE(a.fingerprint(), b.fingerprint());
  b = a;
  b.initial_speeds.push_back(25.0);
  EXPECT_NE(a.fingerprint(), b.fingerprint());
}

TEST(Registration, ElevationWeightWidensFarGroundTermsOnly) {
  // A laser's elevation error moves a ground point along its normal by r delta, a wall point
  // within its plane: only the first term's sigma grows, by sqrt(1 + (r n.e / range)^2).
  OdometryConfig config;
  config.elevation_weight_range = 20.0;
  VoxelMap map(config.voxel_size, config.max_points_per_voxel, config.min_point_distance);
  const Vec3 ground(40.0, 0.0, -1.7), wall(0.0, 15.0, 0.0);
  map.add({{ground, Vec3::UnitZ(), true}, {wall, -Vec3::UnitY(), true}});
  std::vector<Sample> samples = {{ground, Vec3::UnitZ(), 0.0, true}, {wall, -Vec3::UnitY(), 0.0, true}};
  State x;
  x.T = Mat4::Identity();
  x.w = Vec6::Zero();
  const auto matches = match(samples, map, x, 1.0, false, config);
  ASSERT_EQ(matches.size(), 2U);
  const double r = ground.norm(), cos_el = ground.head<2>().norm() / r;
  EXPECT_NEAR(matches[0].sigma_scale, std::sqrt(1.0 + std::pow(r * cos_el / 20.0, 2)), 1e-12);
  EXPECT_NEAR(matches[1].sigma_scale, 1.0, 1e-12);
  config.elevation_weight_range = 0.0;
  for (const auto& c : match(samples, map, x, 1.0, false, config)) EXPECT_EQ(c.sigma_scale, 1.0);
}

TEST(Registration, MapNormalsTakeTheStoredPlaneAndKeepTheTermWithoutOne) {
  // normal_source: map uses the plane stored with a planar map point; a planar keypoint matched
  // to a non-planar map point keeps a point-to-plane term with its own normal (an earlier
  // version dropped it to a point-to-point term, which cost the ideal sensor accuracy).
  OdometryConfig config;
  config.normal_source = NormalSource::kMap;
  VoxelMap map(config.voxel_size, config.max_points_per_voxel, config.min_point_distance);
  const Vec3 tilted = Vec3(0.1, 0.0, 1.0).normalized();
  const Vec3 ground(10.0, 0.0, -1.7), post(0.0, 10.0, 0.0);
  map.add({{ground, tilted, true}, {post, Vec3::UnitZ(), false}});
  const std::vector<Sample> samples = {{ground, Vec3::UnitZ(), 0.0, true}, {post, Vec3::UnitX(), 0.0, true}};
  State x;
  const auto matches = match(samples, map, x, 1.0, false, config);
  ASSERT_EQ(matches.size(), 2U);
  EXPECT_TRUE(matches[0].planar);
  EXPECT_LT((matches[0].n - tilted).norm(), 1e-12);
  EXPECT_TRUE(matches[1].planar);
  EXPECT_LT((matches[1].n - Vec3::UnitX()).norm(), 1e-12);
  config.normal_source = NormalSource::kKeypoint;
  const auto own = match(samples, map, x, 1.0, false, config);
  EXPECT_LT((own[0].n - Vec3::UnitZ()).norm(), 1e-12);
}

TEST(Registration, MapPlanesAreFittedToTheMapPointsAroundTheMatch) {
  // with_map_planes (calibrate.plane_radius): a keypoint whose own normal is tilted is compared
  // with the plane of the map's points around its match; a match on a line (no plane) is dropped.
  OdometryConfig config;
  VoxelMap map(config.voxel_size, config.max_points_per_voxel, config.min_point_distance);
  const Vec3 normal = Vec3(0.05, -0.02, 1.0).normalized();
  std::vector<MapPoint> plane, line;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      const Vec3 p(0.15 * i, 0.15 * j, 0.0);
      // On the plane through (20.3, 0.4, -1.7) with that normal.
      const Vec3 in_plane = p - normal * normal.dot(p);
      plane.push_back({Vec3(20.3, 0.4, -1.7) + in_plane, Vec3::UnitZ(), true});
    }
    for (int j = 0; j < 3; ++j) line.push_back({Vec3(5.3 + 0.01 * j, 8.4 + 0.15 * i, 0.3), Vec3::UnitX(), true});
  }
  map.add(plane);
  map.add(line);
  std::vector<Correspondence> matches(2);
  matches[0].q = plane[12].position;
  matches[0].n = Vec3(0.3, 0.0, -1.0).normalized();  // tilted, and pointing the other way
  matches[0].planar = true;
  matches[1].q = line[4].position;
  matches[1].n = Vec3::UnitX();
  matches[1].planar = true;
  const auto fitted = with_map_planes(matches, map, 0.5);
  ASSERT_EQ(fitted.size(), 1U) << "the line has no plane";
  EXPECT_LT((fitted[0].n + normal).norm(), 1e-9) << "the fitted normal, oriented like the keypoint's";
  EXPECT_NEAR(normal.dot(fitted[0].q - Vec3(20.3, 0.4, -1.7)), 0.0, 1e-12) << "the centroid lies on the plane";
  std::vector<const MapPoint*> near;
  map.within(plane[12].position, 0.16, near);
  EXPECT_EQ(near.size(), 5U) << "the point and its four neighbours 0.15 m away";
}

TEST(Odometry, InvalidConfigThrows) {
  OdometryConfig c;
  c.voxel_size = -1.0;
  EXPECT_THROW(LidarOdometry{c}, InputError);
}

}  // namespace
}  // namespace debias::odometry
