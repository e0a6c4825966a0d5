#include "debias/sim/trajectory.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "debias/base/error.hpp"

namespace debias::sim {
namespace fs = std::filesystem;
using geometry::Mat3;
using geometry::Mat4;
using geometry::Vec3;

Mat4 kitti00_Tr() {
  Mat4 Tr = Mat4::Identity();
  Tr << 4.276802385584e-04, -9.999672484946e-01, -8.084491683471e-03, -1.198459927713e-02,  //
      -7.210626507497e-03, 8.081198471645e-03, -9.999413164504e-01, -5.403984729748e-02,    //
      9.999738645903e-01, 4.859485810390e-04, -7.206933692422e-03, -2.921968648686e-01,     //
      0, 0, 0, 1;
  return Tr;
}

io::Calibration kitti00_calibration() {
  io::Calibration c;
  const double fx = 7.188560000000e+02, cx = 6.071928000000e+02, cy = 1.852157000000e+02;
  const double tx[4] = {0.0, -3.861448000000e+02, 4.538225000000e+01, -3.372877000000e+02};
  const double ty[4] = {0.0, 0.0, -1.130887000000e-01, 2.369057000000e+00};
  const double tz[4] = {0.0, 0.0, 3.779761000000e-03, 4.915215000000e-03};
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix<double, 3, 4> P;
    P << fx, 0, cx, tx[i], 0, fx, cy, ty[i], 0, 0, 1, tz[i];
    c.projection_names.emplace_back(1, static_cast<char>('P')).push_back(static_cast<char>('0' + i));
    c.projections.push_back(P);
  }
  c.Tr = kitti00_Tr();
  c.has_Tr = true;
  return c;
}

SimTrajectory load_kitti_trajectory(const fs::path& poses, const std::optional<fs::path>& calib,
                                    const std::optional<fs::path>& times, std::size_t max_frames) {
  SimTrajectory out;
  auto cam = io::read_poses(poses);
  if (cam.empty()) throw InputError("pose file '" + poses.string() + "' holds no poses");
  if (max_frames > 0 && cam.size() > max_frames) cam.resize(max_frames);
  const fs::path seq_dir = poses.parent_path().parent_path() / "sequences" / poses.stem();
  fs::path calib_path = calib ? *calib : seq_dir / "calib.txt";
  if (calib || fs::exists(calib_path)) {
    out.calib = io::read_calib(calib_path, kitti00_Tr());
  } else {
    spdlog::info("no calib.txt next to '{}': using KITTI 00's Tr", poses.string());
    out.calib = kitti00_calibration();
  }
  const fs::path times_path = times ? *times : seq_dir / "times.txt";
  if (times || fs::exists(times_path)) {
    out.times = io::read_times(times_path);
    if (out.times.size() < cam.size()) {
      throw InputError("times file '" + times_path.string() + "' has " + std::to_string(out.times.size()) +
                       " stamps for " + std::to_string(cam.size()) + " poses");
    }
    out.times.resize(cam.size());
  } else {
    for (std::size_t k = 0; k < cam.size(); ++k) out.times.push_back(0.1 * static_cast<double>(k));
  }
  // Not re-orthonormalized: the written poses must round-trip to the ground truth bit-closely
  // (the devkit's acos amplifies 1e-7 rotation changes), and rays do not mind 1e-7.
  out.T_w_s = io::camera_to_velodyne(cam, out.calib.Tr);
  return out;
}

geometry::Trajectory from_first_pose(const geometry::Trajectory& poses) {
  if (poses.empty() || (poses.front() - geometry::Mat4::Identity()).cwiseAbs().maxCoeff() <= 1e-9) return poses;
  const geometry::Mat4 first_inv = geometry::se3_inverse(poses.front());
  geometry::Trajectory out;
  out.reserve(poses.size());
  for (const auto& T : poses) out.push_back(first_inv * T);
  return out;
}

const base::EnumNames<PathKind>& path_kind_names() {
  static const base::EnumNames<PathKind> n{{{PathKind::kStraight, {"straight"}},
                                            {PathKind::kLoop, {"loop"}},
                                            {PathKind::kHills, {"hills"}},
                                            {PathKind::kStopAndGo, {"stop_and_go"}}}};
  return n;
}
PathKind parse_path_kind(const std::string& name) { return path_kind_names().parse(name, "path"); }

namespace {

/// What the driver of a kStopAndGo path commands: forward speed [m/s] and yaw rate [rad/s].
struct Command {
  double speed = 0, yaw_rate = 0;
};

/// One phase of the schedule: `seconds` long, speed and yaw rate ramping linearly from the
/// previous phase's end values to `speed` and `yaw_rate`.
struct Phase {
  double seconds, speed, yaw_rate;
};

/// The stop-and-go schedule: cruise, brake to a stop, stand, pull away, creep at walking speed,
/// stop, reverse 2 m, stop, turn 90 degrees on the spot, pull away and cruise. Speed ramps take
/// speed / 2 s (2 m/s^2), the turn's yaw rate ramps turn_ramp_seconds; the cruise phases fill
/// what `length` leaves.
std::vector<Phase> stop_and_go_schedule(const PathConfig& cfg) {
  const double v = cfg.speed, ramp = v / 2.0, stop = cfg.stop_seconds;
  const double creep = std::min(1.4, v), back = -std::min(1.0, v);
  const double turn_rate = std::numbers::pi / 2.0 / 4.0;  // 90 degrees in 4 s, ramps included
  const double turn_ramp = std::clamp(cfg.turn_ramp_seconds, 0.0, 2.0);
  // Distance covered outside the two cruise phases.
  const double fixed =
      4 * (v * ramp / 2.0) + 2 * (creep * 0.7 / 2.0) + creep * 5.0 + 2 * (back * 0.5 / 2.0) + back * 2.0;
  const double cruise = std::max(2.0, (cfg.length - fixed) / (2.0 * v));
  return {{0.0, v, 0},
          {cruise, v, 0},
          {ramp, 0, 0},
          {stop, 0, 0},
          {ramp, v, 0},
          {2.0, v, 0},
          {ramp, 0, 0},
          {1.0, 0, 0},
          {0.7, creep, 0},
          {5.0, creep, 0},
          {0.7, 0, 0},
          {stop, 0, 0},
          {0.5, back, 0},
          {2.0, back, 0},
          {0.5, 0, 0},
          {stop, 0, 0},
          {turn_ramp, 0, turn_rate},
          {4.0 - turn_ramp, 0, turn_rate},
          {turn_ramp, 0, 0},
          {1.0, 0, 0},
          {ramp, v, 0},
          {cruise, v, 0}};
}

Command command_at(const std::vector<Phase>& schedule, double t) {
  double start = 0, speed = schedule.front().speed, yaw_rate = schedule.front().yaw_rate;
  for (const Phase& p : schedule) {
    if (t < start + p.seconds) {
      const double f = p.seconds > 0 ? (t - start) / p.seconds : 1.0;
      return {speed + f * (p.speed - speed), yaw_rate + f * (p.yaw_rate - yaw_rate)};
    }
    start += p.seconds;
    speed = p.speed;
    yaw_rate = p.yaw_rate;
  }
  return {schedule.back().speed, 0};
}

double duration(const std::vector<Phase>& schedule) {
  double d = 0;
  for (const Phase& p : schedule) d += p.seconds;
  return d;
}

/// Integrates the schedule (unicycle on flat ground, 50 sub-steps a frame): the poses at the frame times.
SimTrajectory stop_and_go_path(const PathConfig& cfg) {
  if (!(cfg.stop_seconds >= 0)) throw InputError("built-in path stop_and_go needs stop_seconds >= 0");
  SimTrajectory out;
  out.calib = kitti00_calibration();
  const auto schedule = stop_and_go_schedule(cfg);
  const double dt = 1.0 / cfg.rate_hz;
  const auto n = static_cast<std::size_t>(std::floor(duration(schedule) / dt)) + 1;
  constexpr int kSubsteps = 50;
  double x = 0, y = 0, yaw = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    out.T_w_s.push_back(geometry::make_pose(Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(), Vec3(x, y, 0)));
    out.times.push_back(t);
    for (int i = 0; i < kSubsteps; ++i) {
      const double h = dt / kSubsteps, tm = t + (i + 0.5) * h;  // midpoint rule
      const Command c = command_at(schedule, tm);
      const double yaw_mid = yaw + 0.5 * h * c.yaw_rate;
      x += h * c.speed * std::cos(yaw_mid);
      y += h * c.speed * std::sin(yaw_mid);
      yaw += h * c.yaw_rate;
    }
  }
  return out;
}

}  // namespace

SimTrajectory builtin_path(const PathConfig& cfg) {
  if (!(cfg.length > 0) || !(cfg.speed > 0) || !(cfg.rate_hz > 0))
    throw InputError("built-in path needs positive length, speed and rate");
  if (cfg.kind == PathKind::kStopAndGo) return stop_and_go_path(cfg);
  SimTrajectory out;
  out.calib = kitti00_calibration();
  const double dt = 1.0 / cfg.rate_hz;
  const auto n = static_cast<std::size_t>(std::floor(cfg.length / (cfg.speed * dt))) + 1;
  const double pi = std::numbers::pi;
  for (std::size_t k = 0; k < n; ++k) {
    const double s = cfg.speed * dt * static_cast<double>(k);
    Vec3 r = Vec3::Zero();
    Mat3 C = Mat3::Identity();
    switch (cfg.kind) {
      case PathKind::kStraight:
        r = Vec3(s, 0, 0);
        break;
      case PathKind::kLoop: {
        const double R = cfg.length / (2 * pi), a = s / R;
        r = Vec3(R * std::sin(a), R * (1 - std::cos(a)), 0);
        C = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
        break;
      }
      case PathKind::kHills: {
        const double w = 2 * pi / cfg.hill_wavelength;
        r = Vec3(s, 0, cfg.hill_amplitude * std::sin(w * s));
        const double slope = cfg.hill_amplitude * w * std::cos(w * s);
        // Pitch nose-up on an ascent: rotation about y by -atan(slope).
        C = Eigen::AngleAxisd(-std::atan(slope), Vec3::UnitY()).toRotationMatrix();
        break;
      }
      case PathKind::kStopAndGo:
        break;  // returned above
    }
    out.T_w_s.push_back(geometry::make_pose(C, r));
    out.times.push_back(dt * static_cast<double>(k));
  }
  return out;
}

}  // namespace debias::sim
