#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <fstream>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

namespace debias::sim {

namespace {

// The simulated sensor's own per-laser errors, the truth a learned calibration is checked against
// (the calibrate stage's /calibrated/laser_errors uses the same signs and ring order). Rows: ring
// from the bottom (lowest beam first), as the odometry numbers them.
void write_sensor_truth(const Simulator& sim, const std::filesystem::path& file) {
  const LaserTable& table = sim.lasers();
  const LaserCalibration& c = sim.calibration();
  std::ofstream out(file);
  out << "# per laser, ring from the bottom: nominal elevation [deg], elevation error [rad] (the beam leaves this "
         "much above where it is reported), azimuth error [rad], range error [m] (added to every range)\n";
  for (int r = 0; r < table.lasers(); ++r) {
    const auto l = static_cast<std::size_t>(table.lasers() - 1 - r);  // the table lists the highest first
    out << fmt::format("{} {:.6f} {:.17g} {:.17g} {:.17g}\n", r, table.elevation_rad[l] * 180.0 / std::numbers::pi,
                       c.d_elevation_rad[l], c.d_azimuth_rad[l], c.d_range[l]);
  }
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace

void write_kitti_sequence(const Simulator& sim, const std::filesystem::path& root, const std::string& name,
                          const WriteOptions& options) {
  const std::size_t first = options.first, last = std::min(options.last, sim.size());
  if (first >= last) throw std::invalid_argument("write_kitti_sequence: empty frame range");
  const auto dir = root / "sequences" / name;
  std::filesystem::create_directories(dir / "velodyne");
  const bool times = sim.writes_point_times();
  if (times) std::filesystem::create_directories(dir / "velodyne_times");

  // A sequence (or a sub-range) starts its own world at its first frame, as every KITTI
  // sequence does.
  const geometry::Trajectory velo = from_first_pose(geometry::Trajectory(
      sim.poses().begin() + static_cast<long>(first), sim.poses().begin() + static_cast<long>(last)));
  const std::vector<double> stamps(sim.times().begin() + static_cast<long>(first),
                                   sim.times().begin() + static_cast<long>(last));
  io::write_calib(dir / "calib.txt", options.calib);
  write_sensor_truth(sim, dir / "sensor_truth.txt");
  io::write_times(dir / "times.txt", stamps);
  io::write_poses(root / "poses" / (name + ".txt"), io::velodyne_to_camera(velo, options.calib.Tr));

  std::size_t done = 0;
  std::mutex progress_mutex;
  // One frame per task; each frame is itself parallel over firing columns.
  tbb::parallel_for(first, last, [&](std::size_t k) {
    const io::Scan scan = sim.frame(k);
    const auto file = fmt::format("{:06d}.bin", k - first);
    io::write_velodyne_bin(dir / "velodyne" / file, scan);
    if (times) io::write_point_times(dir / "velodyne_times" / file, scan.times);
    if (options.progress) {
      // Count under the lock so the callback sees 1, 2, ..., total in order.
      const std::lock_guard lock(progress_mutex);
      options.progress(++done, last - first);
    }
  });
}

}  // namespace debias::sim
