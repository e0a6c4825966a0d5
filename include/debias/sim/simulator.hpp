#pragma once
// The lidar simulator: casts the Velodyne's beams into the procedural world along a trajectory.
//
// Measurement model for laser l, firing column c of frame k (see sensor.hpp for the angles):
//   time      tau_c = (c / N - 1/2) / rate                       (0 when motion distortion is off)
//   pose      T(t_k + tau_c), geodesic interpolation between neighbouring frames (geometry::interpolate)
//   beam      true direction d(theta_l + dtheta_l, phi_c + dphi_l), sampled by sub-rays over the
//             footprint when beam divergence is on; each sub-ray j returns range r_j and intensity
//             I_j = albedo (w + (1 - w) cos(incidence)) exp(-r_j / attenuation)  (retro: albedo)
//   combine   r = sum e_j r_j / sum e_j (mean), min r_j (first) or argmax e_j (strongest),
//             e_j = g_j I_j with Gaussian footprint weights g_j; I = sum e_j / sum g_j
//   range     r_meas = r + dr_l + walk (1 - I)^p + n,  n ~ N(0, sigma^2)
//   reflect.  clamp(gain I, 0, 1), quantized to 0.01
//   point     p = r_meas d(theta_l, phi_c)  in the sensor frame at tau_c (raw), or
//             T(t_k)^-1 T(t_k + tau_c) p (deskewed, like the KITTI release, with the true motion)
// Returns with I < min_intensity, r outside [min_range, max_range] or a random dropout are lost.
// All randomness is a function of (seed, frame, laser, column), so frame(k) is deterministic and
// thread-safe. Points are written ring by ring (highest laser first), each ring in firing order.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/scan.hpp"
#include "debias/sim/config.hpp"
#include "debias/sim/sensor.hpp"
#include "debias/sim/world.hpp"

namespace debias::sim {

/// One simulated sweep with what a test needs to check the model.
struct SimFrame {
  io::Scan scan;                      ///< points (times filled for raw motion-distorted output)
  std::vector<std::uint16_t> laser;   ///< laser index per point
  std::vector<std::uint32_t> column;  ///< firing column per point
};

class Simulator {
 public:
  /// Builds the procedural world around T_w_s (velodyne frame) once.
  Simulator(const SimConfig& config, geometry::Trajectory T_w_s, std::vector<double> times);
  /// Uses a given (committed) world instead, e.g. a plane for tests.
  Simulator(const SimConfig& config, geometry::Trajectory T_w_s, std::vector<double> times,
            std::shared_ptr<const World> world);

  [[nodiscard]] std::size_t size() const { return T_w_s_.size(); }
  /// Frame k as KITTI stores it. Thread-safe; same (config, k) -> same bytes.
  [[nodiscard]] io::Scan frame(std::size_t k) const;
  [[nodiscard]] SimFrame frame_detailed(std::size_t k) const;

  /// Sensor pose at absolute time t (interpolated; extrapolated with the end segments).
  [[nodiscard]] geometry::Mat4 pose_at(double t) const;

  [[nodiscard]] const SimConfig& config() const { return config_; }
  [[nodiscard]] const geometry::Trajectory& poses() const { return T_w_s_; }
  [[nodiscard]] const std::vector<double>& times() const { return times_; }
  [[nodiscard]] const LaserTable& lasers() const { return table_; }
  [[nodiscard]] const LaserCalibration& calibration() const { return calib_; }
  [[nodiscard]] const World& world() const { return *world_; }
  /// Whether frame() fills per-point times (motion distortion on and raw output).
  [[nodiscard]] bool writes_point_times() const { return config_.biases.motion.enabled && !config_.deskew; }

 private:
  SimConfig config_;
  geometry::Trajectory T_w_s_;
  std::vector<double> times_;
  LaserTable table_;
  LaserCalibration calib_;
  std::shared_ptr<const World> world_;
  void init_beams();
  struct SweepMotion;
  struct Slots;
  /// Rays of columns [c0, c1) of frame k cast and turned into points in `slots`.
  void simulate_columns(std::size_t k, int c0, int c1, const SweepMotion& sweep, Slots& slots) const;
  /// The range a beam's footprint gave, after dropout, noise, the laser's offset and the range
  /// walk; nullopt when dropped or out of range.
  [[nodiscard]] std::optional<double> measured_range(std::size_t k, int laser, int column, double range,
                                                     double intensity) const;
  std::vector<Eigen::Vector3f> true_dirs_;     ///< [column][laser][sub-ray], as the beam leaves
  std::vector<Eigen::Vector3f> nominal_dirs_;  ///< [column][laser], as the point is reported
};

struct WriteOptions {
  io::Calibration calib;  ///< written as calib.txt (Tr converts the poses to camera-0)
  std::size_t first = 0;  ///< frames [first, last) are written; poses/times cover them
  std::size_t last = static_cast<std::size_t>(-1);
  /// Called after each frame with (frames done, total); from worker threads, serialized.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Writes <root>/sequences/<name>/{velodyne/NNNNNN.bin, calib.txt, times.txt} and
/// <root>/poses/<name>.txt (camera-0 frame, T_w_cam = Tr T_w_velo Tr^-1, first pose as given),
/// plus velodyne_times/NNNNNN.bin (float32 s) when the simulator writes raw point times.
/// Frames are simulated in parallel; the files do not depend on the thread count.
void write_kitti_sequence(const Simulator& sim, const std::filesystem::path& root, const std::string& name,
                          const WriteOptions& options);

}  // namespace debias::sim
