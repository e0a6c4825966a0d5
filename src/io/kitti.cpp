#include "debias/io/kitti.hpp"
#include "text_parse.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/base/text_file.hpp"

namespace debias::io {
namespace {

using detail::quoted;

std::ifstream open_text(const fs::path& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw InputError(std::string("cannot open ") + what + " " + quoted(path));
  return in;
}

using detail::parse_numbers;

bool is_blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c); });
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

// KITTI prints rotations with 7 digits (orthonormal to ~3e-7): 1e-4 passes those and catches a
// matrix that is no rotation (scaled, sheared, mirrored), which the metric would silently use.
constexpr double kRotationTolerance = 1e-4;

std::string rotation_problem(const Eigen::Matrix3d& R) {
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > kRotationTolerance) {
    return "the rotation is not orthonormal (max |R^T R - I| = " + number(err) + ", allowed " +
           number(kRotationTolerance) + ")";
  }
  if (R.determinant() < 0) return "the rotation is a reflection (det R = -1)";
  return "";
}

// Below this many points a scan cannot constrain the odometry; its frame rests on the prior.
constexpr std::size_t kFewScanPoints = 100;

// The frame number in a KITTI scan name (000042.bin -> 42); -1 when the name is not a number.
long frame_number(const fs::path& scan) {
  const std::string stem = scan.stem().string();
  if (stem.empty() || stem.size() > 12 ||
      !std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c); }))
    return -1;
  return std::stol(stem);
}

// Scans whose numbers skip (000002.bin, 000004.bin): "000003" named, or "" when consecutive or
// not numbered.
std::string missing_scan_numbers(const std::vector<fs::path>& scans) {
  std::string out;
  std::size_t listed = 0;
  for (std::size_t k = 1; k < scans.size(); ++k) {
    const long a = frame_number(scans[k - 1]), b = frame_number(scans[k]);
    if (a < 0 || b < 0) return "";
    if (b == a + 1) continue;
    if (listed++ < 5) {
      if (!out.empty()) out += ", ";
      out += scans[k - 1].stem().string();
      out += " .. ";
      out += scans[k].stem().string();
    }
  }
  if (listed > 5) out += " and " + std::to_string(listed - 5) + " more";
  return out;
}

// A gap of more than 1.5 frame periods is a dropped frame or a pause the odometry's motion
// prior does not know about; each one is named (first ten), the frame period being the median.
void warn_time_gaps(const std::vector<double>& times, const fs::path& path) {
  if (times.size() < 3) return;
  std::vector<double> dt(times.size() - 1);
  for (std::size_t k = 1; k < times.size(); ++k) dt[k - 1] = times[k] - times[k - 1];
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double period = sorted[sorted.size() / 2];
  std::size_t gaps = 0;
  for (std::size_t k = 1; k < times.size(); ++k) {
    if (dt[k - 1] <= 1.5 * period) continue;
    if (++gaps <= 10) {
      spdlog::warn("times file {} frame {}: {} s after frame {}, {}x the frame period of {} s (a dropped frame?)",
                   quoted(path), k, number(dt[k - 1]), k - 1, number(dt[k - 1] / period), number(period));
    }
  }
  if (gaps > 10) spdlog::warn("times file {}: {} gaps longer than 1.5 frame periods in all", quoted(path), gaps);
}

}  // namespace

void check_Tr(const Mat4& Tr, const std::string& where) {
  if (!Tr.allFinite()) throw InputError(where + ": Tr (velodyne -> camera-0) has a non-finite value");
  const double det = Tr.topLeftCorner<3, 3>().determinant();
  if (!(std::abs(det) > 1e-6)) {
    throw InputError(where + ": Tr (velodyne -> camera-0) is singular (det of its 3x3 part = " + number(det) + ")");
  }
}

Scan read_velodyne_bin(const fs::path& path) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) throw InputError("cannot read scan " + quoted(path) + ": " + ec.message());
  if (bytes % 16 != 0) {
    throw InputError("scan " + quoted(path) + " is truncated or misaligned: " + std::to_string(bytes) +
                     " bytes is not a multiple of 16 (float32 x, y, z, reflectance)");
  }
  std::vector<PointXYZI> raw(bytes / 16);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError("cannot open scan " + quoted(path));
  const std::size_t got = std::fread(raw.data(), 16, raw.size(), f);
  std::fclose(f);
  if (got != raw.size()) throw InputError("short read on scan " + quoted(path));
  Scan scan;
  scan.points.reserve(raw.size());
  for (const auto& p : raw) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.reflectance)) {
      scan.points.push_back(p);
    } else {
      ++scan.dropped_nonfinite;
    }
  }
  return scan;
}

void write_velodyne_bin(const fs::path& path, const Scan& scan) {
  base::write_file_atomically(
      path, {reinterpret_cast<const char*>(scan.points.data()), scan.points.size() * sizeof(PointXYZI)});
}

std::vector<float> read_point_times(const fs::path& path, std::size_t expected_points) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) throw InputError("cannot read point times " + quoted(path) + ": " + ec.message());
  if (bytes != expected_points * sizeof(float)) {
    throw InputError("point times " + quoted(path) + " hold " + std::to_string(bytes / sizeof(float)) +
                     " stamps for a scan of " + std::to_string(expected_points) + " points");
  }
  std::vector<float> t(expected_points);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError("cannot open point times " + quoted(path));
  const std::size_t got = std::fread(t.data(), sizeof(float), t.size(), f);
  std::fclose(f);
  if (got != t.size()) throw InputError("short read on point times " + quoted(path));
  // Times are seconds from the frame's time stamp, which is mid-sweep (the sensor looking
  // forward): t in [-period/2, period/2). A value beyond a quarter second is no sweep of a
  // spinning lidar at 2 Hz or faster: most likely absolute times or another unit.
  constexpr float kMaxSweepOffset = 0.25f;
  float lo = 0, hi = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || std::abs(t[i]) > kMaxSweepOffset) {
      throw InputError("point times " + quoted(path) + " point " + std::to_string(i) + ": " + std::to_string(t[i]) +
                       " s is outside one sweep (expected float32 seconds from the frame's time stamp, within +-" +
                       std::to_string(kMaxSweepOffset) + " s)");
    }
    lo = std::min(lo, t[i]), hi = std::max(hi, t[i]);
  }
  if (lo >= 0.0f && hi > 0.06f) {
    spdlog::warn(
        "point times {} run from {} to {} s: they look measured from the start of the sweep, while debias "
        "takes them from the frame's time stamp at mid-sweep (a half-sweep offset biases the deskew)",
        quoted(path), lo, hi);
  }
  return t;
}

void write_point_times(const fs::path& path, const std::vector<float>& times) {
  base::write_file_atomically(path, {reinterpret_cast<const char*>(times.data()), times.size() * sizeof(float)});
}

Trajectory read_poses(const fs::path& path) {
  auto in = open_text(path, "pose file");
  Trajectory poses;
  std::string line;
  std::vector<double> v;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_blank(line)) continue;
    if (!parse_numbers(line, v) || v.size() != 12) {
      throw InputError("pose file " + quoted(path) + " line " + std::to_string(line_no) +
                       ": expected 12 numbers (3x4 row-major), got '" + line + "'");
    }
    if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
      throw InputError("pose file " + quoted(path) + " line " + std::to_string(line_no) + ": non-finite value");
    }
    Mat4 T = Mat4::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    if (const auto problem = rotation_problem(T.topLeftCorner<3, 3>()); !problem.empty()) {
      throw InputError("pose file " + quoted(path) + " line " + std::to_string(line_no) + ": " + problem);
    }
    poses.push_back(T);
  }
  return poses;
}

void write_poses(const fs::path& path, const Trajectory& poses) {
  std::string text;
  char number[40];
  for (const auto& T : poses) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        std::snprintf(number, sizeof number, (r == 2 && c == 3) ? "%.17e\n" : "%.17e ", T(r, c));
        text += number;
      }
  }
  base::write_file_atomically(path, text);  // like every result: a reader never sees half a trajectory
}

Calibration read_calib(const fs::path& path, const std::optional<Mat4>& fallback_Tr) {
  auto in = open_text(path, "calibration");
  Calibration calib;
  std::string line;
  std::vector<double> v;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_blank(line)) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      throw InputError("calibration " + quoted(path) + " line " + std::to_string(line_no) +
                       ": expected 'NAME: values'");
    }
    const std::string key = line.substr(0, colon);
    if (!parse_numbers(line.substr(colon + 1), v) || v.size() != 12) {
      throw InputError("calibration " + quoted(path) + " line " + std::to_string(line_no) + ": '" + key +
                       "' needs 12 numbers");
    }
    if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
      throw InputError("calibration " + quoted(path) + " line " + std::to_string(line_no) + ": '" + key +
                       "' has a non-finite value");
    }
    Eigen::Matrix<double, 3, 4> M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    if (key == "Tr" || key == "Tr_velo_to_cam") {
      calib.Tr.topRows<3>() = M;
      calib.has_Tr = true;
    } else {
      calib.projection_names.push_back(key);
      calib.projections.push_back(M);
    }
  }
  if (!calib.has_Tr) {
    if (!fallback_Tr) {
      throw InputError("calibration " + quoted(path) +
                       " has no 'Tr' (velodyne -> camera-0); give dataset.Tr in the job for this layout");
    }
    calib.Tr = *fallback_Tr;
    calib.has_Tr = true;
  }
  check_Tr(calib.Tr, "calibration " + quoted(path));
  return calib;
}

void write_calib(const fs::path& path, const Calibration& calib) {
  std::string text;
  char number[32];
  auto row = [&](const std::string& name, const Eigen::Matrix<double, 3, 4>& M) {
    text += name + ":";
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        std::snprintf(number, sizeof number, " %.12e", M(r, c));
        text += number;
      }
    text += "\n";
  };
  for (std::size_t i = 0; i < calib.projections.size(); ++i) row(calib.projection_names[i], calib.projections[i]);
  row("Tr", calib.Tr.topRows<3>());
  base::write_file_atomically(path, text);
}

std::vector<double> read_times(const fs::path& path) {
  auto in = open_text(path, "times file");
  std::vector<double> times;
  std::string line;
  std::vector<double> v;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_blank(line)) continue;
    if (!parse_numbers(line, v) || v.size() != 1 || !std::isfinite(v[0])) {
      throw InputError("times file " + quoted(path) + " line " + std::to_string(line_no) +
                       ": expected one number, got '" + line + "'");
    }
    if (!times.empty() && v[0] <= times.back()) {
      throw InputError("times file " + quoted(path) + " line " + std::to_string(line_no) + ": time " +
                       std::to_string(v[0]) + " does not increase (previous " + std::to_string(times.back()) + ")");
    }
    times.push_back(v[0]);
  }
  return times;
}

void write_times(const fs::path& path, const std::vector<double>& times) {
  std::string text;
  char number[32];
  for (double t : times) {
    std::snprintf(number, sizeof number, "%.6e\n", t);
    text += number;
  }
  base::write_file_atomically(path, text);
}

// Tr as printed in calib.txt is orthonormal only to ~1e-7, so the general inverse keeps the
// camera <-> velodyne round trip exact where the rigid-body inverse would not.
Trajectory camera_to_velodyne(const Trajectory& camera_poses, const Mat4& Tr) {
  const Mat4 Tr_inv = Tr.inverse();
  Trajectory out;
  out.reserve(camera_poses.size());
  for (const auto& T : camera_poses) out.push_back(Tr_inv * T * Tr);
  return out;
}

Trajectory velodyne_to_camera(const Trajectory& velodyne_poses, const Mat4& Tr) {
  const Mat4 Tr_inv = Tr.inverse();
  Trajectory out;
  out.reserve(velodyne_poses.size());
  for (const auto& T : velodyne_poses) out.push_back(Tr * T * Tr_inv);
  return out;
}

KittiSequence::KittiSequence(const fs::path& root, const std::string& name, const std::optional<Mat4>& fallback_Tr)
    : name_(name), dir_(root / "sequences" / name) {
  if (!fs::is_directory(dir_)) throw InputError("sequence folder " + quoted(dir_) + " does not exist");
  const fs::path calib_path = dir_ / "calib.txt";
  if (!fs::exists(calib_path)) {
    if (!fallback_Tr)
      throw InputError("sequence " + name + " has no calibration: " + quoted(calib_path) + " is missing");
    check_Tr(*fallback_Tr, "sequence " + name + ": the job's dataset.Tr");
    calib_.Tr = *fallback_Tr;
    calib_.has_Tr = true;
  } else {
    calib_ = read_calib(calib_path, fallback_Tr);
  }
  const fs::path velo = dir_ / "velodyne";
  if (!fs::is_directory(velo)) throw InputError("sequence " + name + " has no scans: " + quoted(velo) + " is missing");
  for (const auto& e : fs::directory_iterator(velo)) {
    if (e.path().extension() == ".bin") scan_paths_.push_back(e.path());
  }
  std::sort(scan_paths_.begin(), scan_paths_.end());
  if (scan_paths_.empty()) throw InputError("sequence " + name + ": no .bin scans in " + quoted(velo));
  const std::string skipped = missing_scan_numbers(scan_paths_);
  const std::string skipped_note = skipped.empty() ? "" : " (scan numbers skip: " + skipped + ")";
  read_frame_times(skipped, skipped_note);
  const fs::path gt_path = root / "poses" / (name + ".txt");
  if (fs::exists(gt_path)) {
    gt_camera_ = read_poses(gt_path);
    if (gt_camera_.size() != scan_paths_.size()) {
      throw InputError("pose file " + quoted(gt_path) + " has " + std::to_string(gt_camera_.size()) + " poses for " +
                       std::to_string(scan_paths_.size()) + " scans in " + quoted(velo) +
                       (gt_camera_.size() < scan_paths_.size() ? " (missing pose lines)" : " (extra pose lines)") +
                       skipped_note);
    }
    gt_velodyne_ = camera_to_velodyne(gt_camera_, calib_.Tr);
  }
}

void KittiSequence::read_frame_times(const std::string& skipped, const std::string& skipped_note) {
  const fs::path times_path = dir_ / "times.txt";
  if (fs::exists(times_path)) {
    times_ = read_times(times_path);
    if (times_.size() != scan_paths_.size()) {
      throw InputError("times file " + quoted(times_path) + " has " + std::to_string(times_.size()) + " lines for " +
                       std::to_string(scan_paths_.size()) + " scans" + skipped_note);
    }
    if (!skipped.empty()) spdlog::warn("sequence {}: scan numbers skip: {}", name_, skipped);
    warn_time_gaps(times_, times_path);
    return;
  }
  if (skipped.empty()) {
    spdlog::warn("sequence {}: no times.txt, assuming 10 Hz", name_);
    for (std::size_t i = 0; i < scan_paths_.size(); ++i) times_.push_back(0.1 * static_cast<double>(i));
    return;
  }
  // Without times.txt the file numbers are the only clock: a missing scan keeps its time slot.
  spdlog::warn("sequence {}: no times.txt and scans are missing ({} in {}): frames timed at 10 Hz by their numbers",
               name_, skipped, quoted(dir_ / "velodyne"));
  const long first = frame_number(scan_paths_.front());
  for (const auto& p : scan_paths_) times_.push_back(0.1 * static_cast<double>(frame_number(p) - first));
}

Scan KittiSequence::read_scan(std::size_t frame) const {
  Scan scan = read_velodyne_bin(scan_paths_.at(frame));
  if (scan.points.size() < kFewScanPoints) {
    spdlog::warn("scan {} (sequence {} frame {}) has {} points, fewer than {}: its pose rests on the motion prior",
                 quoted(scan_paths_[frame]), name_, frame, scan.points.size(), kFewScanPoints);
  }
  const fs::path tpath = dir_ / "velodyne_times" / scan_paths_[frame].filename();
  if (fs::exists(tpath)) {
    if (scan.dropped_nonfinite != 0) {
      throw InputError("scan " + quoted(scan_paths_[frame]) +
                       " has non-finite points and a per-point time sidecar;"
                       " cannot align them");
    }
    scan.times = read_point_times(tpath, scan.points.size());
  }
  return scan;
}

}  // namespace debias::io
