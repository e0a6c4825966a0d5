#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "debias/cloud/extract.hpp"

namespace debias::cloud {
namespace {

// The value v such that exactly `count` entries of `values` are > v, up to ties; +inf when
// count is 0, -inf when count covers everything. Reorders `values`.
double threshold_keeping(std::vector<float>& values, std::size_t count) {
  if (count == 0 || values.empty()) return std::numeric_limits<double>::infinity();
  if (count >= values.size()) return -std::numeric_limits<double>::infinity();
  // The count-th largest is kept with '>' only if the threshold is just below it, so use the
  // (count+1)-th largest as the threshold.
  const auto nth = values.begin() + static_cast<std::ptrdiff_t>(count);
  std::nth_element(values.begin(), nth, values.end(), std::greater<>());
  return static_cast<double>(*nth);
}

}  // namespace

Thresholds choose_thresholds(const std::vector<io::Scan>& sample, double target_fraction, const ExtractionConfig& config,
                             const ThresholdOptions& options) {
  if (!(target_fraction > 0.0 && target_fraction < 1.0)) {
    throw std::invalid_argument("choose_thresholds: target fraction must be in (0, 1), got " + std::to_string(target_fraction));
  }
  if (sample.empty()) throw std::invalid_argument("choose_thresholds: empty sample of frames");
  const double share = std::clamp(options.intensity_share, 0.0, 1.0);

  // Geometry of every off-ground point: with eps_I = inf, compute_geometry computes exactly
  // the planarity candidates. Frames in parallel, gathered in frame order.
  ExtractionConfig cfg = config;
  cfg.eps_intensity = std::numeric_limits<double>::infinity();
  std::vector<FrameGeometry> geometry(sample.size());
  tbb::parallel_for(std::size_t{0}, sample.size(), [&](std::size_t f) { geometry[f] = compute_geometry(sample[f], cfg); });

  std::size_t total = 0;
  std::vector<float> intensity;
  for (std::size_t f = 0; f < sample.size(); ++f) {
    total += sample[f].points.size();
    intensity.insert(intensity.end(), geometry[f].normalized_intensity.begin(), geometry[f].normalized_intensity.end());
  }
  const auto budget = static_cast<std::size_t>(std::llround(target_fraction * static_cast<double>(total)));
  Thresholds t;
  t.eps_intensity = threshold_keeping(intensity, static_cast<std::size_t>(std::llround(share * static_cast<double>(budget))));

  std::size_t bright = 0;
  std::vector<float> planarity;
  for (const auto& g : geometry) {
    for (std::size_t i = 0; i < g.normalized_intensity.size(); ++i) {
      if (static_cast<double>(g.normalized_intensity[i]) > t.eps_intensity) {
        ++bright;
      } else if (g.computed[i] != 0U && g.local[i].valid) {
        planarity.push_back(g.local[i].planarity);
      }
    }
  }
  t.eps_planarity = threshold_keeping(planarity, budget > bright ? budget - bright : 0);
  return t;
}

}  // namespace debias::cloud
