#include "debias/eval/kitti_metric.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "debias/base/error.hpp"

namespace debias::eval {

using geometry::Mat4;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// The devkit's error pose between two relative motions: inv(delta_result) * delta_gt. Like the
// devkit it uses the general matrix inverse, not the rigid one, so that poses read from files
// with a few digits (rotations orthonormal only to ~1e-6) give the devkit's numbers.
Mat4 pose_error(const Mat4& gt_a, const Mat4& gt_b, const Mat4& res_a, const Mat4& res_b) {
  const Mat4 delta_gt = gt_a.inverse() * gt_b;
  const Mat4 delta_result = res_a.inverse() * res_b;
  return delta_result.inverse() * delta_gt;
}

double rotation_error(const Mat4& E) {
  const double d = 0.5 * (E(0, 0) + E(1, 1) + E(2, 2) - 1.0);
  return std::acos(std::clamp(d, -1.0, 1.0));
}

double translation_error(const Mat4& E) { return E.block<3, 1>(0, 3).norm(); }

void check_pair(const std::string& name, const Trajectory& gt, const Trajectory& result) {
  if (gt.empty()) throw InputError("sequence " + name + ": the ground truth has no poses");
  if (gt.size() != result.size())
    throw InputError("sequence " + name + ": the ground truth has " + std::to_string(gt.size()) +
                     " poses but the result has " + std::to_string(result.size()));
}

// The one-frame relative pose error sums of a sequence.
struct RpeSums {
  double t = 0, r = 0;
  std::size_t pairs = 0;
};

RpeSums rpe_sums(const Trajectory& gt, const Trajectory& result) {
  RpeSums s;
  for (std::size_t k = 1; k < gt.size(); ++k) {
    const Mat4 E = pose_error(gt[k - 1], gt[k], result[k - 1], result[k]);
    s.t += translation_error(E);
    s.r += rotation_error(E);
    ++s.pairs;
  }
  return s;
}

double mean_or_nan(double sum, std::size_t n) { return n == 0 ? kNaN : sum / static_cast<double>(n); }

// Per-length means in reporting units; segment order does not matter for the sums, but the
// summation order is fixed (segment order) so the numbers are reproducible to the last bit.
std::vector<LengthMetrics> per_length_means(const std::vector<const SegmentError*>& segments,
                                            const std::vector<double>& lengths) {
  std::vector<LengthMetrics> out;
  out.reserve(lengths.size());
  for (double len : lengths) {
    LengthMetrics m;
    m.length_m = len;
    double t = 0, r = 0;
    for (const SegmentError* s : segments) {
      if (s->length_m != len) continue;
      t += s->t_err;
      r += s->r_err;
      ++m.segments;
    }
    m.t_err_pct = 100.0 * mean_or_nan(t, m.segments);
    m.r_err_deg_per_100m = 100.0 * kRadToDeg * mean_or_nan(r, m.segments);
    out.push_back(m);
  }
  return out;
}

}  // namespace

std::vector<double> trajectory_distances(const Trajectory& poses, bool float_precision) {
  std::vector<double> dist;
  dist.reserve(poses.size());
  if (poses.empty()) return dist;
  dist.push_back(0.0);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const double step = (poses[i].block<3, 1>(0, 3) - poses[i - 1].block<3, 1>(0, 3)).norm();
    const double d = dist.back() + step;
    // The devkit stores the sum in a vector<float>.
    dist.push_back(float_precision ? static_cast<double>(static_cast<float>(d)) : d);
  }
  return dist;
}

int last_frame_from_segment_length(const std::vector<double>& dist, int first_frame, double len, bool float_precision) {
  const auto a = static_cast<std::size_t>(first_frame);
  // The devkit compares float dist[i] against the float sum dist[first] + len.
  const double threshold =
      float_precision ? static_cast<double>(static_cast<float>(dist[a]) + static_cast<float>(len)) : dist[a] + len;
  const auto it = std::upper_bound(dist.begin() + static_cast<std::ptrdiff_t>(a), dist.end(), threshold);
  return it == dist.end() ? -1 : static_cast<int>(it - dist.begin());
}

std::vector<SegmentError> sequence_segment_errors(const Trajectory& gt_cam, const Trajectory& result_cam,
                                                  const MetricOptions& options) {
  check_pair("(unnamed)", gt_cam, result_cam);
  if (options.step_size < 1) throw InputError("KITTI metric: step_size must be >= 1");
  const std::vector<double> dist = trajectory_distances(gt_cam, options.float_distances);
  std::vector<SegmentError> errors;
  const auto n = static_cast<int>(gt_cam.size());
  for (int a = 0; a < n; a += options.step_size) {
    for (double len : options.lengths) {
      // dist is non-decreasing, so a binary search finds the devkit's linear-scan answer.
      const int b = last_frame_from_segment_length(dist, a, len, options.float_distances);
      if (b == -1) continue;
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      const Mat4 E = pose_error(gt_cam[ua], gt_cam[ub], result_cam[ua], result_cam[ub]);
      SegmentError e;
      e.first_frame = a;
      e.last_frame = b;
      e.length_m = len;
      e.t_err = translation_error(E) / len;
      e.r_err = rotation_error(E) / len;
      e.speed = len / (0.1 * static_cast<double>(b - a + 1));
      errors.push_back(e);
    }
  }
  return errors;
}

SequenceMetrics evaluate_sequence(const std::string& name, const Trajectory& gt_cam, const Trajectory& result_cam,
                                  const MetricOptions& options) {
  check_pair(name, gt_cam, result_cam);
  SequenceMetrics out;
  out.name = name;
  out.segments = sequence_segment_errors(gt_cam, result_cam, options);
  out.path_length_m = trajectory_distances(gt_cam, false).back();

  std::vector<const SegmentError*> segs;
  segs.reserve(out.segments.size());
  double t = 0, r = 0;
  for (const SegmentError& s : out.segments) {
    t += s.t_err;
    r += s.r_err;
    segs.push_back(&s);
  }
  Metrics& m = out.metrics;
  m.frames = gt_cam.size();
  m.segments = out.segments.size();
  m.t_err_pct = 100.0 * mean_or_nan(t, m.segments);
  m.r_err_deg_per_100m = 100.0 * kRadToDeg * mean_or_nan(r, m.segments);
  const RpeSums rpe = rpe_sums(gt_cam, result_cam);
  m.rpe_pairs = rpe.pairs;
  m.rpe_t_cm = 100.0 * mean_or_nan(rpe.t, rpe.pairs);
  m.rpe_r_deg = kRadToDeg * mean_or_nan(rpe.r, rpe.pairs);
  out.per_length = per_length_means(segs, options.lengths);
  return out;
}

Totals pool(const std::vector<SequenceMetrics>& sequences, const MetricOptions& options) {
  Totals totals;
  Metrics& p = totals.pooled;
  std::vector<const SegmentError*> segs;
  double t = 0, r = 0, rpe_t = 0, rpe_r = 0;
  for (const SequenceMetrics& s : sequences) {
    for (const SegmentError& e : s.segments) {
      t += e.t_err;
      r += e.r_err;
      segs.push_back(&e);
    }
    p.frames += s.metrics.frames;
    p.segments += s.segments.size();
    // Per-sequence RPE means times their pair counts give back the sums.
    if (s.metrics.rpe_pairs > 0) {
      rpe_t += s.metrics.rpe_t_cm * static_cast<double>(s.metrics.rpe_pairs);
      rpe_r += s.metrics.rpe_r_deg * static_cast<double>(s.metrics.rpe_pairs);
      p.rpe_pairs += s.metrics.rpe_pairs;
    }
  }
  p.t_err_pct = 100.0 * mean_or_nan(t, p.segments);
  p.r_err_deg_per_100m = 100.0 * kRadToDeg * mean_or_nan(r, p.segments);
  p.rpe_t_cm = mean_or_nan(rpe_t, p.rpe_pairs);
  p.rpe_r_deg = mean_or_nan(rpe_r, p.rpe_pairs);
  totals.per_length = per_length_means(segs, options.lengths);

  // Mean of per-sequence values; a sequence too short for any segment has NaN there and is left
  // out of that mean only.
  Metrics& q = totals.mean_of_sequences;
  q.frames = p.frames;
  q.segments = p.segments;
  q.rpe_pairs = p.rpe_pairs;
  auto mean_of = [&](auto field) {
    double sum = 0;
    std::size_t n = 0;
    for (const SequenceMetrics& s : sequences) {
      const double v = s.metrics.*field;
      if (std::isnan(v)) continue;
      sum += v;
      ++n;
    }
    return mean_or_nan(sum, n);
  };
  q.t_err_pct = mean_of(&Metrics::t_err_pct);
  q.r_err_deg_per_100m = mean_of(&Metrics::r_err_deg_per_100m);
  q.rpe_t_cm = mean_of(&Metrics::rpe_t_cm);
  q.rpe_r_deg = mean_of(&Metrics::rpe_r_deg);
  return totals;
}

}  // namespace debias::eval
