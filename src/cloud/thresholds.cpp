#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "debias/cloud/extract.hpp"

namespace debias::cloud {
namespace {

// A threshold t such that #{values > t} is as close to `count` as ties allow: +inf when count
// is 0, -inf when count covers everything. With v the (count+1)-th largest value, t = v keeps
// the values above v (<= count) and t just below v keeps those >= v (> count); the closer wins.
// Ties matter on noise-free (simulated) planes where many planarities sit at kMaxPlanarity.
// Reorders `values`.
double threshold_keeping(std::vector<float>& values, std::size_t count) {
  if (count == 0 || values.empty()) return std::numeric_limits<double>::infinity();
  if (count >= values.size()) return -std::numeric_limits<double>::infinity();
  const auto nth = values.begin() + static_cast<std::ptrdiff_t>(count);
  std::nth_element(values.begin(), nth, values.end(), std::greater<>());
  const float v = *nth;
  std::size_t above = 0, at_or_above = 0;
  for (const float x : values) {
    above += x > v ? 1 : 0;
    at_or_above += x >= v ? 1 : 0;
  }
  if (at_or_above - count < count - above) {
    return static_cast<double>(std::nextafter(v, -std::numeric_limits<float>::infinity()));
  }
  return static_cast<double>(v);
}

}  // namespace

std::vector<std::size_t> threshold_sample_frames(std::size_t frames, std::size_t max_samples) {
  std::vector<std::size_t> out;
  if (frames == 0 || max_samples == 0) return out;
  const std::size_t n = std::min(frames, max_samples);
  for (std::size_t j = 0; j < n; ++j) out.push_back(j * frames / n);
  return out;
}

Thresholds choose_thresholds(const std::vector<io::Scan>& sample, double target_fraction,
                             const ExtractionConfig& config, const ThresholdOptions& options) {
  if (!(target_fraction > 0.0 && target_fraction < 1.0)) {
    throw std::invalid_argument("choose_thresholds: target fraction must be in (0, 1), got " +
                                std::to_string(target_fraction));
  }
  if (sample.empty()) throw std::invalid_argument("choose_thresholds: empty sample of frames");
  const double share = std::clamp(options.intensity_share, 0.0, 1.0);

  // Geometry of every off-ground point: with eps_I = inf, compute_geometry computes exactly
  // the planarity candidates. Frames in parallel; each keeps only its I r^2 and planarity
  // values (not the whole geometry), gathered in frame order.
  ExtractionConfig cfg = config;
  cfg.eps_intensity = std::numeric_limits<double>::infinity();
  cfg.ground_samples.count = 0;  // extra to the budget
  struct Values {
    std::vector<float> intensity;  // every point
    std::vector<float> planarity;  // candidates with a valid neighbourhood, 0-th index aligned below
    std::vector<float> candidate_intensity;
  };
  std::vector<Values> values(sample.size());
  tbb::parallel_for(std::size_t{0}, sample.size(), [&](std::size_t f) {
    thread_local FrameGeometry g;
    compute_geometry(sample[f], cfg, g);
    Values& v = values[f];
    v.intensity = g.normalized_intensity;
    for (std::size_t i = 0; i < g.computed.size(); ++i) {
      if (g.computed[i] != 0U && g.local[i].valid) {
        v.planarity.push_back(g.local[i].planarity);
        v.candidate_intensity.push_back(g.normalized_intensity[i]);
      }
    }
  });

  std::size_t total = 0;
  std::vector<float> intensity;
  for (std::size_t f = 0; f < sample.size(); ++f) {
    total += sample[f].points.size();
    intensity.insert(intensity.end(), values[f].intensity.begin(), values[f].intensity.end());
  }
  const auto budget = static_cast<std::size_t>(std::llround(target_fraction * static_cast<double>(total)));
  Thresholds t;
  t.eps_intensity =
      threshold_keeping(intensity, static_cast<std::size_t>(std::llround(share * static_cast<double>(budget))));

  // Points kept for intensity, and the planarity of the off-ground candidates that are not.
  std::size_t bright = 0;
  for (const auto& v : values) {
    for (const float x : v.intensity) bright += static_cast<double>(x) > t.eps_intensity ? 1 : 0;
  }
  std::vector<float> planarity;
  for (const auto& v : values) {
    for (std::size_t j = 0; j < v.planarity.size(); ++j) {
      if (!(static_cast<double>(v.candidate_intensity[j]) > t.eps_intensity)) planarity.push_back(v.planarity[j]);
    }
  }
  t.eps_planarity = threshold_keeping(planarity, budget > bright ? budget - bright : 0);
  return t;
}

}  // namespace debias::cloud
