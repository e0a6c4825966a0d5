#pragma once
// A folder of scans, one file a frame: KITTI .bin, .pcd or .ply (one kind a folder), ordered by
// name (numerically when every name is a number) or by a times file.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "debias/io/point_fields.hpp"
#include "debias/io/scan.hpp"

namespace debias::io {

namespace fs = std::filesystem;

struct ScanFolderOptions {
  fs::path scans;                 ///< the folder
  std::optional<fs::path> times;  ///< one time a line (scans in name order) or "name time" a line
  double rate_hz = 10.0;          ///< frame rate without a times file
  PointTimeOptions point_times;
};

/// Validated on open: one kind of scan file, times increasing and one a scan; the first scan is
/// read to resolve the unit and reference of its per-point times (point_fields.hpp).
class ScanFolder {
 public:
  /// Throws InputError naming what is missing or inconsistent.
  ScanFolder(std::string name, const ScanFolderOptions& options);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] std::size_t size() const { return paths_.size(); }
  /// Seconds, one a frame: the times file's (plus half a frame period when the per-point times
  /// are measured from the sweep's start, so a frame is stamped mid-sweep) or rate_hz's.
  [[nodiscard]] const std::vector<double>& times() const { return times_; }
  [[nodiscard]] const fs::path& scan_path(std::size_t frame) const { return paths_.at(frame); }
  /// ".bin", ".pcd" or ".ply".
  [[nodiscard]] const std::string& extension() const { return extension_; }
  [[nodiscard]] const PointTimeOptions& point_times() const { return point_times_; }
  /// Frame `frame`, with per-point times when its format has a time field; thread-safe.
  [[nodiscard]] Scan read_scan(std::size_t frame) const;

 private:
  std::string name_;
  std::vector<fs::path> paths_;
  std::vector<double> times_;
  std::string extension_;
  PointTimeOptions point_times_;
};

}  // namespace debias::io
