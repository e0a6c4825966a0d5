#pragma once
// The sequences of a job, real or simulated, behind one interface: scans are produced on demand
// (read from disk or simulated), never all held in memory.
#include <memory>
#include <string>
#include <vector>

#include "debias/io/scan.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

class SequenceSource {
 public:
  virtual ~SequenceSource() = default;
  [[nodiscard]] virtual const std::string& name() const = 0;
  [[nodiscard]] virtual std::size_t size() const = 0;
  /// Frame `frame`; thread-safe.
  [[nodiscard]] virtual io::Scan scan(std::size_t frame) const = 0;
  [[nodiscard]] virtual const std::vector<double>& times() const = 0;
  [[nodiscard]] virtual bool has_ground_truth() const = 0;
  /// T_w_velo per frame (empty without ground truth).
  [[nodiscard]] virtual const geometry::Trajectory& ground_truth_velodyne() const = 0;
  /// Velodyne -> camera-0, for writing and scoring trajectories in the camera frame.
  [[nodiscard]] virtual const geometry::Mat4& Tr() const = 0;
  /// A digest of the data files the sequence is read from (name below the dataset root, size
  /// and modification time of each scan, pose, calibration and time file): a changed file
  /// changes the keys of every stage that depends on it. For a simulated sequence, only the
  /// pose and calibration files it is driven by (the job's settings cover the rest).
  [[nodiscard]] virtual std::string input_identity() const = 0;
};

/// Writes T_w_velo of `seq` as <dir>/<seq>.txt (KITTI, camera-0 frame through Tr()) and
/// <dir>/<seq>.tum (TUM: the same camera-frame poses stamped with the frame times).
void write_trajectory_files(const fs::path& dir, const SequenceSource& seq, const geometry::Trajectory& T_w_velo);

/// "name size mtime" of a file (name relative to `root`), or "name missing": for scans, too many
/// and too large to read for a skip test.
std::string file_identity(const fs::path& file, const fs::path& root);

/// "name size digest-of-the-content" of a small text file (poses, calib, times), or "name
/// missing": a copy, a fresh checkout or a restored archive (new mtimes, same content) keeps the
/// stages that read it current.
std::string content_identity(const fs::path& file, const fs::path& root);

/// Opens every sequence of the job (training sequences first, then test sequences). Validation
/// errors (missing folders, pose counts) are raised here, before any stage starts.
std::vector<std::shared_ptr<SequenceSource>> open_sequences(const Job& job);

/// KISS-ICP's correction of the KITTI vertical-angle calibration error: each point rotated by
/// `degrees` about the horizontal axis perpendicular to its azimuth.
void correct_vertical_angle(io::Scan& scan, double degrees);

}  // namespace debias::pipeline
