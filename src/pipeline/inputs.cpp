#include "inputs.hpp"

#include <algorithm>
#include <sstream>
#include <utility>

#include "debias/base/error.hpp"
#include "debias/features/registry.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {

namespace {

/// Odometry feature name -> its dataset in the store (one table, so name and path cannot diverge).
const std::vector<std::pair<std::string, std::string>>& odometry_features() {
  static const std::vector<std::pair<std::string, std::string>> table = {{"velocity6", kOdometry + "/velocity"}};
  return table;
}

/// The store dataset of an odometry feature, or empty for any other name.
std::string odometry_feature_path(const std::string& name) {
  for (const auto& [n, path] : odometry_features())
    if (n == name) return path;
  return {};
}

/// The store dataset that holds feature set `part` frame by frame.
std::string frame_input_path(const std::string& part) {
  const std::string odometry_path = odometry_feature_path(part);
  return odometry_path.empty() ? kExtract + "/features/" + part : odometry_path;
}

}  // namespace

const std::vector<std::string>& odometry_feature_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : odometry_features()) out.push_back(entry.first);
    return out;
  }();
  return names;
}

std::vector<std::string> feature_parts(const std::string& spec) {
  std::vector<std::string> parts;
  std::stringstream ss(spec);
  for (std::string p; std::getline(ss, p, '+');) parts.push_back(p);
  if (spec.empty() || spec.back() == '+') parts.push_back("");
  for (const auto& p : parts) {
    if (features::feature_registry().contains(p) || !odometry_feature_path(p).empty()) continue;
    std::string known;
    for (const auto& n : features::feature_registry().names()) known += " " + n;
    for (const auto& n : odometry_feature_names()) known += " " + n;
    throw InputError("feature set '" + p + "' in '" + spec + "' is unknown; known:" + known +
                     " (join several with '+')");
  }
  return parts;
}

bool has_frame_inputs(const io::H5Store& store, const std::string& spec) {
  for (const auto& part : feature_parts(spec))
    if (!store.exists(frame_input_path(part))) return false;
  return true;
}

Eigen::MatrixXd read_frame_inputs(const io::H5Store& store, const std::string& spec, const std::string& seq) {
  std::vector<Eigen::MatrixXd> blocks;
  Eigen::Index cols = 0;
  const std::vector<std::string> parts = feature_parts(spec);
  for (const auto& part : parts) {
    const std::string path = frame_input_path(part);
    const bool from_odometry = !odometry_feature_path(part).empty();
    if (!store.exists(path)) {
      throw InputError("sequence " + seq + ": feature set '" + part + "' is not in " + store.path().string() +
                       (from_odometry ? " (run the odometry stage first)" : ""));
    }
    blocks.push_back(store.read_matrix(path));
    if (blocks.back().rows() != blocks.front().rows()) {
      throw InputError("sequence " + seq + ": feature set '" + part + "' has " + std::to_string(blocks.back().rows()) +
                       " frames in " + store.path().string() + ", '" + parts.front() + "' " +
                       std::to_string(blocks.front().rows()));
    }
    cols += blocks.back().cols();
  }
  Eigen::MatrixXd out(blocks.front().rows(), cols);
  Eigen::Index at = 0;
  for (const auto& b : blocks) {
    out.middleCols(at, b.cols()) = b;
    at += b.cols();
  }
  return out;
}

Eigen::MatrixXd centred_moving_average(const Eigen::MatrixXd& per_frame, int width) {
  if (width <= 1 || per_frame.rows() == 0) return per_frame;
  const Eigen::Index n = per_frame.rows(), half = width / 2;
  Eigen::MatrixXd prefix = Eigen::MatrixXd::Zero(n + 1, per_frame.cols());
  for (Eigen::Index i = 0; i < n; ++i) prefix.row(i + 1) = prefix.row(i) + per_frame.row(i);
  Eigen::MatrixXd out(n, per_frame.cols());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index lo = std::max<Eigen::Index>(0, i - half), hi = std::min<Eigen::Index>(n, i + half + 1);
    out.row(i) = (prefix.row(hi) - prefix.row(lo)) / static_cast<double>(hi - lo);
  }
  return out;
}

namespace {

Eigen::MatrixXd windowed(const Eigen::MatrixXd& per_frame, int kappa, InputWindow window) {
  const Eigen::Index n = per_frame.rows(), k = kappa;
  if (window == InputWindow::kFrame) return per_frame.bottomRows(n - k);
  Eigen::MatrixXd out(n - k, per_frame.cols());
  // A running sum is exact enough here (features are O(1), windows short) and O(N) per column.
  Eigen::RowVectorXd sum = per_frame.middleRows(1, k).colwise().sum();
  for (Eigen::Index tau = k; tau < n; ++tau) {
    if (tau > k) sum += per_frame.row(tau) - per_frame.row(tau - k);
    out.row(tau - k) = sum / static_cast<double>(k);
  }
  return out;
}

}  // namespace

Eigen::MatrixXd window_inputs(const Eigen::MatrixXd& raw, int kappa, InputWindow window, int smoothing,
                              int slow_average) {
  const Eigen::MatrixXd fast = windowed(centred_moving_average(raw, smoothing), kappa, window);
  if (slow_average <= 1) return fast;
  // The slow copy is centred on frame tau; over hundreds of frames, centring it on the window
  // instead would move it by kappa/2 frames, which changes nothing measurable.
  const Eigen::Index n = raw.rows();
  Eigen::MatrixXd out(fast.rows(), 2 * fast.cols());
  out << fast, centred_moving_average(raw, slow_average).bottomRows(n - kappa);
  return out;
}

Eigen::VectorXd clip_targets(const Eigen::VectorXd& y, double c) {
  if (c <= 0 || y.size() < 3) return y;
  const auto median = [](std::vector<double> v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  const double med = median(std::vector<double>(y.data(), y.data() + y.size()));
  const Eigen::VectorXd dev = (y.array() - med).abs();
  const double mad = 1.4826 * median(std::vector<double>(dev.data(), dev.data() + dev.size()));
  if (!(mad > 0)) return y;
  return y.array().min(med + c * mad).max(med - c * mad);
}

}  // namespace debias::pipeline
