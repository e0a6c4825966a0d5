#pragma once
// Trajectories that drive the simulator: real KITTI ground truth, or built-in test paths.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "debias/base/enum_names.hpp"
#include "debias/geometry/se3.hpp"
#include "debias/io/kitti.hpp"

namespace debias::sim {

/// Velodyne-frame poses T_w_s(k) with their time stamps and the calibration to write out.
struct SimTrajectory {
  geometry::Trajectory T_w_s;
  std::vector<double> times;  ///< seconds, strictly increasing
  io::Calibration calib;      ///< Tr (velodyne -> camera-0) and projections, written as calib.txt
};

/// Tr of KITTI odometry sequence 00 (kitti-gt/sequences/00/calib.txt), used when a pose file
/// comes without calibration.
geometry::Mat4 kitti00_Tr();
/// The full calib.txt of KITTI 00 (P0..P3 and Tr).
io::Calibration kitti00_calibration();

/// Loads a KITTI camera-0 pose file and converts it with Tr: T_w_velo = Tr^-1 T_w_cam Tr.
/// calib/times default to <poses>/../sequences/<stem>/{calib.txt,times.txt} when those exist,
/// else KITTI 00's Tr and 10 Hz. `max_frames` = 0 keeps all frames.
SimTrajectory load_kitti_trajectory(const std::filesystem::path& poses,
                                    const std::optional<std::filesystem::path>& calib = std::nullopt,
                                    const std::optional<std::filesystem::path>& times = std::nullopt,
                                    std::size_t max_frames = 0);

enum class PathKind {
  kStraight,  ///< along +x on flat ground
  kLoop,      ///< a circle of circumference `length`, turning left, returning to the start
  kHills,     ///< straight in x, height z = amplitude sin(2 pi x / wavelength), pitched along it
  /// Straight in x with what real drives do and steady paths do not: braking to a stop, standing
  /// `stop_seconds`, pulling away, creeping at walking speed, a short reverse and a turn on the
  /// spot, each stop with 2 m/s^2 braking and acceleration (see builtin_path for the schedule).
  kStopAndGo
};
const base::EnumNames<PathKind>& path_kind_names();
PathKind parse_path_kind(const std::string& name);

struct PathConfig {
  PathKind kind = PathKind::kStraight;
  double length = 200.0;  ///< [m]
  double speed = 10.0;    ///< [m/s]
  double rate_hz = 10.0;  ///< frame rate
  double hill_amplitude = 3.0;
  double hill_wavelength = 120.0;
  double stop_seconds = 3.0;  ///< kStopAndGo: how long each stop stands still [s]
  /// kStopAndGo: how long the turn on the spot takes to reach its yaw rate and to stop [s];
  /// 0 = a step, as a skid-steer robot turns (a car's steering takes about half a second).
  double turn_ramp_seconds = 0.5;
};

/// Poses every 1/rate_hz seconds along the path (first pose at the origin; level except on
/// hills, whose first pose is pitched with the slope), calib = KITTI 00.
SimTrajectory builtin_path(const PathConfig& config);

/// The poses seen from the first one (T_0^-1 T_k), so a ground truth starts at the identity as
/// KITTI's does; the simulator keeps the world's poses. A trajectory that starts at the identity
/// within 1e-9 (a KITTI-driven one, after Tr's round trip) is returned as it is.
geometry::Trajectory from_first_pose(const geometry::Trajectory& poses);

}  // namespace debias::sim
