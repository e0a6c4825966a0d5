#pragma once
// Stretches of a ground truth that repeat one frame-to-frame motion: a constant-velocity fill,
// not a measurement. A GPS/INS trajectory changes its relative motion by a median 0.08-0.18
// degree from one frame to the next (KITTI 00..10); KITTI 00's frames 0..14 and 06's 2..12
// agree to 0.0002 degree, and 00 has three more such stretches (346..361, 2274..2289,
// 2943..2960; at 346 the step jumps from 0.816 to a constant 0.707 m and back to 0.649 m).
// Odometry scored there is scored against the fill (KITTI 00: our odometry and PCL's GICP both
// read the scans as accelerating where the fill is constant). scripts/check_ground_truth.py is
// the same check for any pose file, with the jitter statistics.
#include <cstddef>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::eval {

struct RepeatedMotionOptions {
  double max_rotation_change_deg = 0.02;  ///< the poses are printed to 7 digits: ~0.005 degree of noise
  double max_translation_change_m = 0.005;
  double min_step_m = 0.05;  ///< slower frames count as standing (a parked car rightly repeats the identity)
  std::size_t min_frames = 5;
};

/// Poses first_frame..last_frame (inclusive) whose consecutive relative motions all agree.
struct RepeatedMotion {
  std::size_t first_frame = 0;
  std::size_t last_frame = 0;
};

/// The stretches of at least options.min_frames poses whose relative motions T_k^-1 T_k+1 differ
/// from the one before by less than the thresholds, while moving.
std::vector<RepeatedMotion> find_repeated_motion(const geometry::Trajectory& poses,
                                                 const RepeatedMotionOptions& options = {});

}  // namespace debias::eval
