#pragma once
// KITTI odometry layout: <root>/sequences/NN/{velodyne/*.bin, calib.txt, times.txt},
// <root>/poses/NN.txt (camera-0 poses, 3x4 row-major, one frame a line).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"
#include "debias/io/scan.hpp"

namespace debias::io {

namespace fs = std::filesystem;
using geometry::Mat4;
using geometry::Trajectory;

/// Reads a KITTI .bin scan (float32 x, y, z, reflectance). Throws InputError when the size is
/// not a multiple of 16 bytes. Non-finite points are dropped and counted in Scan::dropped_nonfinite.
Scan read_velodyne_bin(const fs::path& path);
/// The writers create the folders and replace the file by a rename (base::write_file_atomically):
/// a reader never sees half a file, and a path that cannot be written is an InputError naming it.
/// Writes a scan as KITTI .bin (times are not part of the format; see write_point_times).
void write_velodyne_bin(const fs::path& path, const Scan& scan);
/// Per-point time stamps sidecar velodyne_times/NNNNNN.bin: one float32 per point of the scan, in
/// its order, seconds from the frame's time stamp (times.txt), which is mid-sweep, when the sensor
/// looks forward: t in [-period/2, period/2), negative before. Values beyond +-0.25 s or not
/// finite are an InputError naming the file and point; times all >= 0 reaching past 0.06 s
/// (measured from the sweep's start) are warned.
std::vector<float> read_point_times(const fs::path& path, std::size_t expected_points);
void write_point_times(const fs::path& path, const std::vector<float>& times);

/// Reads a KITTI pose file; every line must hold 12 finite numbers whose rotation is orthonormal
/// within 1e-4 (errors name file and line).
Trajectory read_poses(const fs::path& path);
/// Writes poses in KITTI format (12 numbers a line, %e with full double precision).
void write_poses(const fs::path& path, const Trajectory& poses);

/// calib.txt of a sequence: projection matrices and Tr (velodyne -> camera-0).
struct Calibration {
  std::vector<std::string> projection_names;  ///< P0..P3 as found
  std::vector<Eigen::Matrix<double, 3, 4>> projections;
  Mat4 Tr = Mat4::Identity();  ///< maps velodyne points into the camera-0 frame
  bool has_Tr = false;
};
/// Throws InputError (prefixed by `where`) unless Tr is finite with an invertible 3x3 part.
void check_Tr(const Mat4& Tr, const std::string& where);
/// Reads calib.txt. A file without Tr is an error unless `fallback_Tr` is given; every value
/// must be finite and Tr invertible.
Calibration read_calib(const fs::path& path, const std::optional<Mat4>& fallback_Tr = std::nullopt);
void write_calib(const fs::path& path, const Calibration& calib);

/// Reads times.txt (seconds, one a line, strictly increasing; gaps are checked by KittiSequence).
std::vector<double> read_times(const fs::path& path);
void write_times(const fs::path& path, const std::vector<double>& times);

/// T_w_velo(k) = Tr^-1 T_w_cam(k) Tr  (docs/architecture.md, Conventions).
Trajectory camera_to_velodyne(const Trajectory& camera_poses, const Mat4& Tr);
/// T_w_cam(k) = Tr T_w_velo(k) Tr^-1.
Trajectory velodyne_to_camera(const Trajectory& velodyne_poses, const Mat4& Tr);

/// One sequence of a KITTI-layout dataset, validated on open (calibration present, times
/// increasing, as many poses as scans when ground truth exists). Warned by name: time gaps over
/// 1.5 frame periods, scan numbers that skip, scans under 100 points (when read). Scans are read
/// on demand.
class KittiSequence {
 public:
  /// Opens <root>/sequences/<name>. Throws InputError naming what is missing or inconsistent.
  KittiSequence(const fs::path& root, const std::string& name, const std::optional<Mat4>& fallback_Tr = std::nullopt);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] std::size_t size() const { return scan_paths_.size(); }
  [[nodiscard]] const Calibration& calib() const { return calib_; }
  [[nodiscard]] const std::vector<double>& times() const { return times_; }
  [[nodiscard]] bool has_ground_truth() const { return !gt_velodyne_.empty(); }
  /// Ground truth in the velodyne frame (T_w_velo, first pose the world origin of the camera).
  [[nodiscard]] const Trajectory& ground_truth_velodyne() const { return gt_velodyne_; }
  /// Ground truth as stored (camera-0 frame).
  [[nodiscard]] const Trajectory& ground_truth_camera() const { return gt_camera_; }
  [[nodiscard]] const fs::path& scan_path(std::size_t frame) const { return scan_paths_.at(frame); }
  /// Reads frame `frame` (with per-point times if a velodyne_times/ sidecar exists).
  [[nodiscard]] Scan read_scan(std::size_t frame) const;

 private:
  /// times.txt, or 10 Hz by file number without it; `skipped` lists scan numbers that skip.
  void read_frame_times(const std::string& skipped, const std::string& skipped_note);

  std::string name_;
  fs::path dir_;
  Calibration calib_;
  std::vector<double> times_;
  std::vector<fs::path> scan_paths_;
  Trajectory gt_camera_, gt_velodyne_;
};

}  // namespace debias::io
