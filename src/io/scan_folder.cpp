#include "debias/io/scan_folder.hpp"
#include "text_parse.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/pointcloud_files.hpp"

namespace debias::io {
namespace {

using detail::quoted;

bool all_digits(const std::string& s) {
  return !s.empty() && s.size() < 19 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

double median_period(const std::vector<double>& times, double fallback) {
  if (times.size() < 2) return fallback;
  std::vector<double> dt(times.size() - 1);
  for (std::size_t k = 1; k < times.size(); ++k) dt[k - 1] = times[k] - times[k - 1];
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

// The times file: one number a line for the scans in name order, or "name time" a line, which
// also orders the frames.
void read_times_file(const fs::path& file, std::vector<fs::path>& paths, std::vector<double>& times) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot open times file " + quoted(file));
  std::map<std::string, std::size_t> by_name;
  for (std::size_t k = 0; k < paths.size(); ++k) by_name[paths[k].filename().string()] = k;
  std::vector<std::pair<double, fs::path>> named;
  std::vector<double> plain;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string at = "times file " + quoted(file) + " line " + std::to_string(line_no) + ": ";
    char* end = nullptr;
    const std::string& number = tok.back();
    const double t = std::strtod(number.c_str(), &end);
    if (tok.size() > 2 || end == number.c_str() || *end != '\0' || !std::isfinite(t)) {
      throw InputError(at + "expected a time, or a scan's file name and its time, got '" + line + "'");
    }
    if ((tok.size() == 2 ? plain.size() : named.size()) != 0) {
      throw InputError(at + "mixes lines of one and of two columns");
    }
    if (tok.size() == 1) {
      plain.push_back(t);
      continue;
    }
    const auto it = by_name.find(fs::path(tok[0]).filename().string());
    if (it == by_name.end())
      throw InputError(at + "no scan '" + tok[0] + "' in " + quoted(paths.front().parent_path()));
    named.emplace_back(t, paths[it->second]);
    by_name.erase(it);
  }
  if (!named.empty()) {
    if (!by_name.empty()) {
      throw InputError("times file " + quoted(file) + " has no time for scan '" + by_name.begin()->first + "' (" +
                       std::to_string(by_name.size()) + " scans unlisted)");
    }
    std::stable_sort(named.begin(), named.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    paths.clear();
    for (const auto& [t, p] : named) {
      if (!times.empty() && t <= times.back()) {
        throw InputError("times file " + quoted(file) + ": scans '" + paths.back().filename().string() + "' and '" +
                         p.filename().string() + "' have the same time " + std::to_string(t));
      }
      times.push_back(t);
      paths.push_back(p);
    }
    return;
  }
  if (plain.size() != paths.size()) {
    throw InputError("times file " + quoted(file) + " has " + std::to_string(plain.size()) + " times for " +
                     std::to_string(paths.size()) + " scans in " + quoted(paths.front().parent_path()));
  }
  for (std::size_t k = 1; k < plain.size(); ++k) {
    if (plain[k] <= plain[k - 1]) {
      throw InputError("times file " + quoted(file) + ": time " + std::to_string(plain[k]) + " of scan " +
                       std::to_string(k) + " does not increase (previous " + std::to_string(plain[k - 1]) + ")");
    }
  }
  times = plain;
}

constexpr std::size_t kFewScanPoints = 100;

}  // namespace

ScanFolder::ScanFolder(std::string name, const ScanFolderOptions& options)
    : name_(std::move(name)), point_times_(options.point_times) {
  const fs::path& dir = options.scans;
  if (!fs::is_directory(dir))
    throw InputError("sequence " + name_ + ": scan folder " + quoted(dir) + " does not exist");
  std::map<std::string, std::size_t> counts;
  std::size_t others = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext == ".bin" || ext == ".pcd" || ext == ".ply") {
      ++counts[ext];
      paths_.push_back(e.path());
    } else {
      ++others;
    }
  }
  if (paths_.empty()) {
    throw InputError("sequence " + name_ + ": no .bin, .pcd or .ply scans in " + quoted(dir) + " (" +
                     std::to_string(others) + " other files)");
  }
  if (counts.size() > 1) {
    std::string found;
    for (const auto& [ext, n] : counts) found += (found.empty() ? "" : ", ") + std::to_string(n) + " " + ext;
    throw InputError("sequence " + name_ + ": " + quoted(dir) + " mixes scan formats (" + found +
                     "); one folder holds one kind");
  }
  extension_ = counts.begin()->first;
  const bool numbered =
      std::all_of(paths_.begin(), paths_.end(), [](const fs::path& p) { return all_digits(p.stem().string()); });
  std::sort(paths_.begin(), paths_.end(), [numbered](const fs::path& a, const fs::path& b) {
    if (numbered) {
      const auto na = std::stoll(a.stem().string()), nb = std::stoll(b.stem().string());
      if (na != nb) return na < nb;
    }
    return a.filename() < b.filename();
  });
  if (options.times) {
    read_times_file(*options.times, paths_, times_);
  } else {
    for (std::size_t k = 0; k < paths_.size(); ++k) times_.push_back(static_cast<double>(k) / options.rate_hz);
  }
  if (extension_ == ".bin" || !point_times_.enabled) {
    point_times_.enabled = false;
    return;
  }
  const DecodedCloud first = read_point_cloud_fields(paths_.front(), point_times_);
  if (first.raw_times.empty()) {
    point_times_.enabled = false;
    return;
  }
  const double period = median_period(times_, 1.0 / options.rate_hz);
  point_times_ = resolve_point_times(point_times_, first, period, "scan " + quoted(paths_.front()));
  // Frames are stamped mid-sweep, where the odometry places each scan's pose.
  for (double& t : times_) t += point_times_.shift;
  spdlog::info("sequence {}: per-point times from field '{}' in {}, {}", name_, first.time_field,
               to_string(point_times_.unit),
               point_times_.reference == TimeReference::kSweepStart ? "from the sweep's start" : "from the stamp");
}

Scan ScanFolder::read_scan(std::size_t frame) const {
  const fs::path& path = paths_.at(frame);
  Scan scan;
  if (extension_ == ".bin") {
    scan = read_velodyne_bin(path);
  } else {
    DecodedCloud c = read_point_cloud_fields(path, point_times_);
    if (point_times_.enabled) convert_point_times(c, point_times_, "scan " + quoted(path));
    scan = std::move(c.scan);
  }
  if (scan.points.size() < kFewScanPoints) {
    spdlog::warn("scan {} (sequence {} frame {}) has {} points, fewer than {}: its pose rests on the motion prior",
                 quoted(path), name_, frame, scan.points.size(), kFewScanPoints);
  }
  return scan;
}

}  // namespace debias::io
