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
//
// Opt-in, for degenerate-geometry studies (WorldConfig::scene, job key `sim.world.scene`):
// `tunnel` (smooth walls and a flat ceiling along the whole track, nothing else), `open_field`
// (open land everywhere; density 0 leaves bare ground), `highway` (highway everywhere).
//
// Every trajectory starts at the world origin, so with one seed every sequence begins in the
// same district. SimConfig::world_seed (job key `sim.world.seed: per_sequence`, which mixes the
// seed with the sequence name, see sequence_world_seed) gives each sequence its own world; the
// sensor's calibration and noise keep SimConfig::seed. The default stays `shared` so existing
// jobs keep producing the same bytes.
#include <cstdint>

#include "debias/geometry/se3.hpp"
#include "debias/sim/config.hpp"
#include "debias/sim/world.hpp"

namespace debias::sim {

/// Builds and commits the world around T_w_s (velodyne-frame poses).
World generate_world(const WorldConfig& config, const geometry::Trajectory& T_w_s, std::uint64_t seed);

}  // namespace debias::sim
