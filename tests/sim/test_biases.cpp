// Each bias source changes what it should and nothing else.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_fixture.hpp"

using namespace debias::sim;

namespace {

// Index the points of a frame by (laser, column) to compare two frames slot by slot.
std::map<std::pair<int, int>, debias::io::PointXYZI> by_slot(const SimFrame& f) {
  std::map<std::pair<int, int>, debias::io::PointXYZI> m;
  for (std::size_t i = 0; i < f.scan.size(); ++i) m[{f.laser[i], static_cast<int>(f.column[i])}] = f.scan.points[i];
  return m;
}

}  // namespace

TEST(SimBias, ElevationOffsetMovesEachRingOnFlatGroundByTheExpectedAmount) {
  auto c = simtest::ideal();
  c.biases.calibration.enabled = true;
  c.biases.calibration.range_sigma = 0.0;
  c.biases.calibration.elevation_sigma_deg = 0.2;
  const auto sim = simtest::single_pose(c, simtest::flat_ground());
  const auto& el = sim.lasers().elevation_rad;
  const auto& d = sim.calibration().d_elevation_rad;
  double spread = 0.0;
  for (double x : d) spread = std::max(spread, std::abs(x));
  EXPECT_GT(spread, 0.1 * std::numbers::pi / 180);  // drawn, not zero
  const SimFrame f = sim.frame_detailed(0);
  ASSERT_GT(f.scan.size(), 10000u);
  for (std::size_t i = 0; i < f.scan.size(); ++i) {
    const int l = f.laser[i];
    const auto& p = f.scan.points[i];
    // The beam travels along theta + d_theta; the point is reported along theta.
    const double r = simtest::kHeight / std::sin(-(el[l] + d[l]));
    const double ring = r * std::cos(el[l]);
    EXPECT_NEAR(std::hypot(double(p.x), double(p.y)), ring, 2e-4 * ring) << "laser " << l;
    EXPECT_NEAR(p.z, r * std::sin(el[l]), 2e-4 * r);
  }
}

TEST(SimBias, RangeOffsetMovesPointsAlongTheBeamOnly) {
  auto c = simtest::ideal();
  const auto w = simtest::flat_ground();
  const auto ideal = by_slot(simtest::single_pose(c, w).frame_detailed(0));
  c.biases.calibration.enabled = true;
  c.biases.calibration.elevation_sigma_deg = 0.0;
  c.biases.calibration.range_sigma = 0.02;
  const auto sim = simtest::single_pose(c, w);
  const auto biased = by_slot(sim.frame_detailed(0));
  ASSERT_EQ(ideal.size(), biased.size());
  for (const auto& [slot, p] : biased) {
    const auto& q = ideal.at(slot);
    const double dr = simtest::range_of(p) - simtest::range_of(q);
    EXPECT_NEAR(dr, sim.calibration().d_range[slot.first], 1e-4);
    // Same direction.
    const Eigen::Vector3d a(p.x, p.y, p.z), b(q.x, q.y, q.z);
    EXPECT_NEAR(a.normalized().dot(b.normalized()), 1.0, 1e-9);
    EXPECT_FLOAT_EQ(p.reflectance, q.reflectance);
  }
}

TEST(SimBias, RangeWalkGrowsWithDarkness) {
  auto w = std::make_shared<World>();
  w->add_plane({10, 0, 0}, {-1, 0, 0}, 50.0, {0.05f, false});  // dark wall ahead
  w->add_plane({-10, 0, 0}, {1, 0, 0}, 50.0, {0.9f, false});   // bright wall behind
  w->commit();
  auto c = simtest::ideal();
  c.sensor.reflectance_gain = 1.0;  // written reflectance = received intensity
  const auto ideal = by_slot(simtest::single_pose(c, w).frame_detailed(0));
  c.biases.range_walk.enabled = true;
  const auto walked = by_slot(simtest::single_pose(c, w).frame_detailed(0));
  ASSERT_EQ(ideal.size(), walked.size());
  double dark = 0, bright = 0;
  for (const auto& [slot, p] : walked) {
    const auto& q = ideal.at(slot);
    const double dr = simtest::range_of(p) - simtest::range_of(q);
    EXPECT_NEAR(dr, c.biases.range_walk.walk_m * std::pow(1.0 - q.reflectance, 2.0), 2.5e-3);
    (p.x > 0 ? dark : bright) = dr;
    EXPECT_FLOAT_EQ(p.reflectance, q.reflectance);
  }
  EXPECT_GT(dark, bright + 0.01);
}

TEST(SimBias, FootprintMakesMixedPixelsAtDepthEdgesOnly) {
  // A near wall covering the half-space y > 0 in front of a far wall.
  auto w = std::make_shared<World>();
  std::vector<Eigen::Vector3f> v = {{5, 0, -20}, {5, 40, -20}, {5, 40, 20}, {5, 0, 20}};
  std::vector<Eigen::Vector3i> t = {{0, 1, 2}, {0, 2, 3}};
  std::vector<Material> m(2, Material{0.4f, false});
  w->add_triangles(v, t, m);
  w->add_plane({10, 0, 0}, {-1, 0, 0}, 40.0, {0.4f, false});
  w->commit();
  auto c = simtest::ideal();
  c.sensor.azimuth_steps = 7200;  // 0.05 deg: several columns inside a 3 mrad footprint
  auto count_mixed = [&](const Simulator& sim) {
    int mixed = 0;
    const auto scan = sim.frame(0);
    for (const auto& p : scan.points)
      if (p.x > 5.05 && p.x < 9.95 && std::abs(p.z) < 1.0) ++mixed;
    return mixed;
  };
  EXPECT_EQ(count_mixed(simtest::single_pose(c, w)), 0);
  c.biases.footprint.enabled = true;
  const auto sim = simtest::single_pose(c, w);
  EXPECT_GT(count_mixed(sim), 0);
  // Away from the edge a wall is one surface: the range error stays within the range spread of
  // the footprint over the (oblique) wall, r tan(incidence) * half-angle; head-on it vanishes.
  const double half_angle = 1.5e-3;
  const auto scan = sim.frame(0);
  int checked = 0;
  for (const auto& p : scan.points) {
    const double phi = std::atan2(p.y, p.x);
    if (std::abs(phi) > 0.05 && std::abs(phi) < 1.0 && std::abs(p.z) < 0.5 && p.x > 0) {
      const double wall = p.y > 0 ? 5.0 : 10.0;
      const double r = wall / std::cos(phi);
      EXPECT_NEAR(p.x, wall, r * std::tan(std::abs(phi)) * half_angle * std::cos(phi) + 2e-4) << p.x << " " << p.y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(SimBias, FootprintBiasesGrazingGroundReturns) {
  auto c = simtest::ideal();
  const auto w = simtest::flat_ground();
  c.biases.footprint.enabled = true;
  const auto sim = simtest::single_pose(c, w);
  const SimFrame f = sim.frame_detailed(0);
  double far_bias = 0, near_bias = 0;
  int n_far = 0, n_near = 0;
  for (std::size_t i = 0; i < f.scan.size(); ++i) {
    const double dz = f.scan.points[i].z + simtest::kHeight;  // height above the true plane
    const double r = simtest::range_of(f.scan.points[i]);
    if (r > 30) far_bias += dz, ++n_far;
    if (r < 6) near_bias += dz, ++n_near;
  }
  ASSERT_GT(n_far, 0);
  ASSERT_GT(n_near, 0);
  // A grazing footprint spreads the pulse over metres of range; the leading-edge detector fires
  // on its near part, so far rings rise above the plane; steep near rings barely change.
  EXPECT_GT(far_bias / n_far, 5 * std::abs(near_bias / n_near));
  EXPECT_GT(far_bias / n_far, 5e-3);
}

TEST(SimBias, MotionDistortionFollowsTheSweepAndDeskewUndoesIt) {
  auto w = std::make_shared<World>();
  w->add_plane({30, 0, 0}, {-1, 0, 0}, 60.0, {0.4f, false});
  w->commit();
  const double v = 20.0;  // m/s along +x
  debias::geometry::Trajectory T(3, Eigen::Matrix4d::Identity());
  for (int k = 0; k < 3; ++k) T[static_cast<std::size_t>(k)](0, 3) = v * 0.1 * k;
  auto c = simtest::ideal();
  const Simulator still(c, T, {0.0, 0.1, 0.2}, w);
  const auto s0 = still.frame(1);
  for (const auto& p : s0.points) EXPECT_NEAR(p.x, 30.0 - 2.0, 1e-3);
  EXPECT_FALSE(still.frame(1).has_times());

  c.biases.motion.enabled = true;
  const Simulator raw(c, T, {0.0, 0.1, 0.2}, w);
  const auto s = raw.frame(1);
  ASSERT_TRUE(s.has_times());
  float tmin = 1, tmax = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    // Measured from where the sensor was at its own time.
    EXPECT_NEAR(s.points[i].x, 30.0 - 2.0 - v * s.times[i], 2e-3);
    tmin = std::min(tmin, s.times[i]);
    tmax = std::max(tmax, s.times[i]);
  }
  EXPECT_LT(tmin, -0.015f);
  EXPECT_GT(tmax, 0.015f);

  c.deskew = true;
  const Simulator desk(c, T, {0.0, 0.1, 0.2}, w);
  const auto d = desk.frame(1);
  EXPECT_FALSE(d.has_times());
  for (const auto& p : d.points) EXPECT_NEAR(p.x, 30.0 - 2.0, 2e-3);
}

TEST(SimBias, NoiseIsZeroMeanWithTheConfiguredSigma) {
  auto c = simtest::ideal();
  const auto w = simtest::flat_ground();
  const auto ideal = by_slot(simtest::single_pose(c, w).frame_detailed(0));
  c.sensor.range_noise_sigma = 0.02;
  const auto noisy = by_slot(simtest::single_pose(c, w).frame_detailed(0));
  double s1 = 0, s2 = 0;
  int n = 0;
  for (const auto& [slot, p] : noisy) {
    const double dr = simtest::range_of(p) - simtest::range_of(ideal.at(slot));
    s1 += dr, s2 += dr * dr, ++n;
  }
  ASSERT_GT(n, 5000);
  EXPECT_NEAR(s1 / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(s2 / n), 0.02, 0.002);
}
