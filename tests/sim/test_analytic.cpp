// Known answers: ranges to a plane and to a cylinder.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_fixture.hpp"

using namespace debias::sim;

TEST(SimAnalytic, RayToPlaneAndCylinder) {
  World w;
  w.add_plane({0, 0, -2}, {0, 0, 1}, 100.0, {0.3f, false});
  w.add_cylinder({10, 0, -2}, {10, 0, 5}, 0.5, {0.4f, false});
  w.add_sphere({0, 20, 0}, 2.0, {0.5f, false});
  w.commit();
  std::vector<Ray> rays(4);
  rays[0] = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 0, -1), 1e3f};
  rays[1] = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), 1e3f};
  rays[2] = {Eigen::Vector3f(0, 0.3f, 1), Eigen::Vector3f(1, 0, 0), 1e3f};
  rays[3] = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 1, 0), 1e3f};
  std::vector<Hit> hits(rays.size());
  w.cast(rays, hits);
  ASSERT_TRUE(hits[0].valid && hits[1].valid && hits[2].valid && hits[3].valid);
  EXPECT_NEAR(hits[0].t, 2.0, 1e-5);
  EXPECT_NEAR(hits[0].cos_incidence, 1.0, 1e-6);
  EXPECT_NEAR(hits[1].t, 9.5, 1e-4);  // cylinder side, perpendicular
  EXPECT_NEAR(hits[1].cos_incidence, 1.0, 1e-4);
  EXPECT_NEAR(hits[2].t, 10.0 - std::sqrt(0.25 - 0.09), 1e-4);  // off-axis chord of the circle
  EXPECT_NEAR(hits[2].cos_incidence, std::sqrt(0.25 - 0.09) / 0.5, 1e-3);
  EXPECT_NEAR(hits[3].t, 18.0, 1e-4);
  EXPECT_FLOAT_EQ(hits[1].material.albedo, 0.4f);
}

TEST(SimAnalytic, IdealSensorOnFlatGroundHitsThePlaneAtTheNominalRange) {
  const auto sim = simtest::single_pose(simtest::ideal(), simtest::flat_ground());
  const SimFrame f = sim.frame_detailed(0);
  const auto& el = sim.lasers().elevation_rad;
  std::size_t n_down = 0;
  for (double e : el) n_down += e < -0.01 ? 1 : 0;
  // Lasers pointing down see the plane in every column; the few near horizontal reach beyond
  // max range and are lost.
  EXPECT_GE(f.scan.size(), n_down * 360 - 360 * 8);
  for (std::size_t i = 0; i < f.scan.size(); ++i) {
    const auto& p = f.scan.points[i];
    EXPECT_NEAR(p.z, -simtest::kHeight, 2e-4 * std::max(1.0, simtest::range_of(p) / 10.0));
    const double expected = simtest::kHeight / std::sin(-el[f.laser[i]]);
    EXPECT_NEAR(simtest::range_of(p), expected, 1e-4 * expected);
    EXPECT_GE(p.reflectance, 0.0f);
    EXPECT_LE(p.reflectance, 1.0f);
  }
}

TEST(SimAnalytic, RangeToAVerticalCylinder) {
  auto w = std::make_shared<World>();
  w->add_cylinder({8, 0, -5}, {8, 0, 5}, 0.4, {0.5f, false});
  w->commit();
  auto c = simtest::ideal();
  c.sensor.azimuth_steps = 3600;
  const auto sim = simtest::single_pose(c, w);
  const SimFrame f = sim.frame_detailed(0);
  ASSERT_GT(f.scan.size(), 100u);
  for (const auto& p : f.scan.points) {
    // Every point lies on the cylinder surface.
    const double rho = std::hypot(p.x - 8.0, double(p.y));
    EXPECT_NEAR(rho, 0.4, 2e-4);
  }
}

TEST(SimAnalytic, LaserTablesMatchTheDatasheets) {
  SensorConfig s;
  auto t = laser_table(s);
  ASSERT_EQ(t.lasers(), 64);
  EXPECT_NEAR(t.elevation_rad.front() * 180 / std::numbers::pi, 2.0, 1e-9);
  EXPECT_NEAR(t.elevation_rad.back() * 180 / std::numbers::pi, -24.8, 1e-9);
  s.model = SensorModel::kHdl32;
  EXPECT_EQ(laser_table(s).lasers(), 32);
  s.model = SensorModel::kVlp16;
  t = laser_table(s);
  EXPECT_EQ(t.lasers(), 16);
  EXPECT_NEAR(t.elevation_rad.front() * 180 / std::numbers::pi, 15.0, 1e-9);
}
