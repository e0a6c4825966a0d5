#pragma once
// Procedural street world laid out around a trajectory.
//
// Everything is a pure function of (seed, world position): the ground height at (x, y) comes from
// the nearest point of the track (its height minus the sensor height, a road crown falling off
// both sides, a curb and sidewalk, then terrain), and objects are generated per cell of an
// `object_cell` grid from hash(seed, cell). So a place visited twice (KITTI 00 has loops) shows
// the same world, independent of which frame passes it. The type of each `district_size` cell
// (urban: facades with recesses and gaps, poles, signs, parked cars; residential: houses, fences,
// trees; open fields; highway: wide road, guard rails, noise walls) makes the geometry, and with
// it the odometry bias, vary along the path. A lane of +-2.3 m around the track is always free.
#include <cstdint>

#include "debias/geometry/se3.hpp"
#include "debias/sim/config.hpp"
#include "debias/sim/world.hpp"

namespace debias::sim {

/// Builds and commits the world around T_w_s (velodyne-frame poses).
World generate_world(const WorldConfig& config, const geometry::Trajectory& T_w_s, std::uint64_t seed);

}  // namespace debias::sim
