#include "debias/io/tum.hpp"
#include "text_parse.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "debias/base/error.hpp"

namespace debias::io {
namespace {

using detail::quoted;

bool skipped(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

std::string text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

StampedTrajectory read_tum(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open pose file " + quoted(path));
  StampedTrajectory out;
  std::string line;
  std::vector<double> v;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (skipped(line)) continue;
    const std::string at = "pose file " + quoted(path) + " line " + std::to_string(line_no) + ": ";
    if (!detail::parse_numbers(line, v) || v.size() != 8) {
      throw InputError(at + "expected 8 numbers (TUM: time tx ty tz qx qy qz qw), got '" + line + "'");
    }
    if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
      throw InputError(at + "non-finite value");
    }
    if (!out.times.empty() && v[0] <= out.times.back()) {
      throw InputError(at + "time " + text(v[0]) + " does not increase (previous " + text(out.times.back()) + ")");
    }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw InputError(at + "the quaternion (qx qy qz qw) has norm " + text(q.norm()) + ", not 1");
    }
    q.normalize();
    out.times.push_back(v[0]);
    out.poses.push_back(geometry::make_pose(q.toRotationMatrix(), geometry::Vec3(v[1], v[2], v[3])));
  }
  return out;
}

void write_tum(const fs::path& path, const std::vector<double>& times, const geometry::Trajectory& poses) {
  if (times.size() != poses.size()) {
    throw std::logic_error("write_tum " + path.string() + ": " + std::to_string(times.size()) + " times for " +
                           std::to_string(poses.size()) + " poses");
  }
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw InputError("cannot write pose file " + quoted(tmp));
  errno = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Quaterniond q(Eigen::Matrix3d(poses[k].topLeftCorner<3, 3>()));
    const Eigen::Vector3d t = poses[k].topRightCorner<3, 1>();
    std::fprintf(f, "%.9f %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", times[k], t.x(), t.y(), t.z(), q.x(), q.y(),
                 q.z(), q.w());
  }
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError("cannot write pose file " + quoted(path) + ": " + std::strerror(err));
  }
  fs::rename(tmp, path);
}

PoseFormat detect_pose_format(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open pose file " + quoted(path));
  std::string line;
  std::vector<double> v;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (skipped(line)) continue;
    if (detail::parse_numbers(line, v) && v.size() == 12) return PoseFormat::kKitti;
    if (detail::parse_numbers(line, v) && v.size() == 8) return PoseFormat::kTum;
    throw InputError("pose file " + quoted(path) + " line " + std::to_string(line_no) +
                     ": neither KITTI (12 numbers) nor TUM (8 numbers: time tx ty tz qx qy qz qw): '" + line + "'");
  }
  throw InputError("pose file " + quoted(path) + " holds no poses");
}

std::string to_string(PoseFormat format) { return format == PoseFormat::kKitti ? "kitti" : "tum"; }

std::vector<long> associate_by_time(const std::vector<double>& reference, const std::vector<double>& query,
                                    double max_diff) {
  std::vector<long> out(query.size(), -1);
  std::size_t j = 0;
  for (std::size_t k = 0; k < query.size(); ++k) {
    while (j + 1 < reference.size() && std::abs(reference[j + 1] - query[k]) <= std::abs(reference[j] - query[k])) ++j;
    if (!reference.empty() && std::abs(reference[j] - query[k]) <= max_diff) out[k] = static_cast<long>(j);
  }
  return out;
}

geometry::Trajectory poses_at_times(const StampedTrajectory& gt, const std::vector<double>& times, double max_gap,
                                    const std::string& where) {
  constexpr double kSame = 1e-6;
  geometry::Trajectory out;
  out.reserve(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double t = times[k];
    const auto after = std::lower_bound(gt.times.begin(), gt.times.end(), t - kSame);
    const auto i = static_cast<std::size_t>(after - gt.times.begin());
    if (i < gt.times.size() && std::abs(gt.times[i] - t) <= kSame) {
      out.push_back(gt.poses[i]);
      continue;
    }
    if (i == 0 || i == gt.times.size()) {
      throw InputError(where + " frame " + std::to_string(k) + ": time " + text(t) +
                       " s is outside the ground truth's " +
                       (gt.times.empty() ? std::string("(no poses)")
                                         : text(gt.times.front()) + " .. " + text(gt.times.back()) + " s"));
    }
    const double gap = gt.times[i] - gt.times[i - 1];
    if (gap > max_gap) {
      throw InputError(where + " frame " + std::to_string(k) + ": time " + text(t) +
                       " s falls in a gap of the ground truth of " + text(gap) + " s (" + text(gt.times[i - 1]) +
                       " .. " + text(gt.times[i]) + ")");
    }
    out.push_back(geometry::interpolate(gt.poses[i - 1], gt.poses[i], (t - gt.times[i - 1]) / gap));
  }
  return out;
}

}  // namespace debias::io
