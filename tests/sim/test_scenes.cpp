// Opt-in scenes (tunnel, open field, highway) and world seeds of their own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"
#include "sim_fixture.hpp"

using namespace debias::sim;

namespace {

SimTrajectory straight(double length) {
  PathConfig pc;
  pc.length = length;
  return builtin_path(pc);
}

SimConfig ideal_in(Scene scene) {
  auto c = simtest::ideal();
  c.world.scene = scene;
  return c;
}

}  // namespace

TEST(SimScene, TunnelHasWallsAndCeilingAtTheirDistanceAndNothingElse) {
  const auto traj = straight(60.0);
  const auto c = ideal_in(Scene::kTunnel);
  const Simulator sim(c, traj.T_w_s, traj.times);
  EXPECT_EQ(sim.world().cylinder_count(), 0u);
  EXPECT_EQ(sim.world().sphere_count(), 0u);
  // Inner wall faces at road half width + walkway; the ceiling's underside tunnel_height above
  // the road centre, which lies sensor_height below the sensor.
  const double wall = c.world.road_half_width + c.world.tunnel_walkway;
  const double ceiling = c.world.tunnel_height - c.world.sensor_height;
  const auto scan = sim.frame(traj.T_w_s.size() / 2);
  ASSERT_GT(scan.size(), 10000u);
  std::size_t left = 0, right = 0, top = 0;
  for (const auto& p : scan.points) {
    EXPECT_LE(std::abs(p.y), wall + 0.01);
    EXPECT_LE(p.z, ceiling + 0.01);
    if (p.z > -1.4 && p.z < ceiling - 0.2 && std::abs(p.y) > 4.0) {
      EXPECT_NEAR(std::abs(p.y), wall, 0.01) << p.x << " " << p.y << " " << p.z;
      ++(p.y > 0 ? left : right);
    }
    if (p.z > ceiling - 0.2) {
      EXPECT_NEAR(p.z, ceiling, 0.01);
      ++top;
    }
  }
  EXPECT_GT(left, 1000u);
  EXPECT_GT(right, 1000u);
  EXPECT_GT(top, 10u);  // only the few upward lasers reach it, far ahead and behind
}

TEST(SimScene, OpenFieldWithoutObjectsIsBareGround) {
  const auto traj = straight(60.0);
  auto c = ideal_in(Scene::kOpenField);
  c.world.density = 0.0;
  const Simulator field(c, traj.T_w_s, traj.times);
  EXPECT_EQ(field.world().cylinder_count(), 0u);
  EXPECT_EQ(field.world().sphere_count(), 0u);
  const auto scan = field.frame(traj.T_w_s.size() / 2);
  ASSERT_GT(scan.size(), 10000u);
  float top = -1e9f;
  for (const auto& p : scan.points) top = std::max(top, p.z);
  // Terrain undulates by at most 0.8 m beside the road: nothing rises anywhere near the sensor.
  EXPECT_LT(top, -0.7f);
  // The same drive through the default street world sees buildings, poles and trees.
  const Simulator street(ideal_in(Scene::kStreet), traj.T_w_s, traj.times);
  float street_top = -1e9f;
  for (const auto& p : street.frame(traj.T_w_s.size() / 2).points) street_top = std::max(street_top, p.z);
  EXPECT_GT(street_top, 1.0f);
}

TEST(SimScene, HighwayEverywhereHasGuardRailsOnBothSides) {
  const auto traj = straight(80.0);
  const auto c = ideal_in(Scene::kHighway);
  const Simulator sim(c, traj.T_w_s, traj.times);
  // Guard rail: inner face 0.55 m beyond the widened (1.6x) road edge, 0.45..0.8 m above the
  // ground there (about 1.95 m below the sensor).
  const double rail = 1.6 * c.world.road_half_width + 0.55;
  std::size_t left = 0, right = 0;
  for (const auto& p : sim.frame(traj.T_w_s.size() / 2).points) {
    if (std::abs(std::abs(p.y) - rail) < 0.05 && p.z > -1.55 && p.z < -1.1) ++(p.y > 0 ? left : right);
  }
  EXPECT_GT(left, 30u);
  EXPECT_GT(right, 30u);
}

TEST(SimWorldSeed, ChangesTheWorldButNotTheSensor) {
  PathConfig pc;
  pc.kind = PathKind::kLoop;
  pc.length = 80.0;
  const auto traj = builtin_path(pc);
  SimConfig c;
  c.seed = 5;
  c.sensor.azimuth_steps = 360;
  c.biases = BiasConfig::all();
  const Simulator base(c, traj.T_w_s, traj.times);
  c.world_seed = 5;  // the same seed, given explicitly: the same bytes as leaving it unset
  const Simulator same(c, traj.T_w_s, traj.times);
  c.world_seed = 6;
  const Simulator other(c, traj.T_w_s, traj.times);
  auto bytes = [](const debias::io::Scan& s) {
    return std::string(reinterpret_cast<const char*>(s.points.data()), s.points.size() * sizeof(s.points[0]));
  };
  EXPECT_EQ(bytes(base.frame(3)), bytes(same.frame(3)));
  EXPECT_NE(bytes(base.frame(3)), bytes(other.frame(3)));
  EXPECT_NE(base.world().triangle_count() + base.world().cylinder_count(),
            other.world().triangle_count() + other.world().cylinder_count());
  EXPECT_EQ(base.calibration().d_elevation_rad, other.calibration().d_elevation_rad);
  EXPECT_EQ(base.calibration().d_range, other.calibration().d_range);
}

TEST(SimWorldSeed, PerSequenceSeedIsAFixedMixOfSeedAndName) {
  EXPECT_EQ(sequence_world_seed(2026, "00"), sequence_world_seed(2026, "00"));
  EXPECT_NE(sequence_world_seed(2026, "00"), sequence_world_seed(2026, "01"));
  EXPECT_NE(sequence_world_seed(2026, "00"), sequence_world_seed(2027, "00"));
  EXPECT_NE(sequence_world_seed(2026, "00"), 2026u);
  // Pinned: a change of the mixing would silently move every per-sequence world.
  EXPECT_EQ(sequence_world_seed(2026, "00"), 9629362551680732756ULL);
}

TEST(SimScene, ParsesItsNames) {
  for (const auto s : {Scene::kStreet, Scene::kTunnel, Scene::kOpenField, Scene::kHighway})
    EXPECT_EQ(parse_scene(to_string(s)), s);
  EXPECT_THROW(parse_scene("forest"), std::exception);
}
