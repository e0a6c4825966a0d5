#include "debias/cloud/range_image.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace debias::cloud {
namespace {

// Ring starts by scan order, KITTI layout: each ring starts at the front and turns
// counter-clockwise, so it ends where the azimuth passes from quadrant IV into I. A minimum
// ring length guards against jitter around azimuth 0 inside one ring.
std::vector<std::size_t> ring_starts_front(const io::Scan& scan, std::size_t min_length) {
  std::vector<std::size_t> starts{0};
  const auto& p = scan.points;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const bool crosses = p[i - 1].x > 0.0F && p[i - 1].y < 0.0F && p[i].x > 0.0F && p[i].y >= 0.0F;
    if (crosses && i - starts.back() >= min_length) starts.push_back(i);
  }
  return starts;
}

// Rings that start and end behind the sensor (either turning direction, as the simulator
// writes them): the ring ends where the azimuth wraps across +-pi between x < 0 returns.
std::vector<std::size_t> ring_starts_back(const io::Scan& scan, std::size_t min_length) {
  std::vector<std::size_t> starts{0};
  const auto& p = scan.points;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const bool crosses = p[i - 1].x < 0.0F && p[i].x < 0.0F && ((p[i - 1].y < 0.0F) != (p[i].y < 0.0F));
    if (crosses && i - starts.back() >= min_length) starts.push_back(i);
  }
  return starts;
}

// atan2 to ~1.2e-5 rad (a column is 3e-3 rad wide): Abramowitz & Stegun 4.4.49 for atan on [0, 1] plus
// octant folding. Hand-written because libm's atan2f was 5 % of extraction, called per point.
float fast_atan2(float y, float x) {
  const float ax = std::fabs(x);
  const float ay = std::fabs(y);
  const float mx = std::max(ax, ay);
  if (mx == 0.0F) return 0.0F;
  const float a = std::min(ax, ay) / mx;
  const float s = a * a;
  float r = a * (0.9998660F + s * (-0.3302995F + s * (0.1801410F + s * (-0.0851330F + s * 0.0208351F))));
  if (ay > ax) r = 1.57079637F - r;
  if (x < 0.0F) r = 3.14159274F - r;
  return y < 0.0F ? -r : r;
}

float elevation(const io::PointXYZI& p) { return std::atan2(p.z, std::hypot(p.x, p.y)); }

// Range, validity and azimuth column of every point.
void set_range_and_column(const io::Scan& scan, const RangeImageConfig& config, RangeImage& image) {
  const std::size_t n = scan.points.size();
  const float col_scale = static_cast<float>(config.columns) / (2.0F * std::numbers::pi_v<float>);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = scan.points[i];
    image.range[i] = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    // NaN ranges fail the comparison, so non-finite points are invalid (and get column 0).
    image.valid[i] = image.range[i] >= config.min_range && std::isfinite(image.range[i]) ? 1 : 0;
    if (image.valid[i] == 0U) continue;
    const int c = static_cast<int>((fast_atan2(p.y, p.x) + std::numbers::pi_v<float>)*col_scale);
    image.column[i] = static_cast<std::uint16_t>(std::clamp(c, 0, config.columns - 1));
  }
}

bool plausible_rings(std::size_t count, const RangeImageConfig& config) {
  return static_cast<int>(count) >= config.min_rings && static_cast<int>(count) <= config.max_rings;
}

// The first point of each ring, front or back split.
std::vector<std::size_t> ring_starts(const io::Scan& scan, const RangeImageConfig& config) {
  if (scan.points.empty()) return {};
  const auto min_length = static_cast<std::size_t>(config.columns / 8);
  // KITTI splits at the front; but the back split also cuts a KITTI sweep into about as many
  // pieces (mid-ring, at +-pi), and a sweep split at the back can show a few front
  // "boundaries" on rings that only see things ahead. So the front split wins unless the
  // back split finds clearly more rings.
  auto starts = ring_starts_front(scan, min_length);
  auto back = ring_starts_back(scan, min_length);
  if (plausible_rings(back.size(), config) &&
      (!plausible_rings(starts.size(), config) || 2 * back.size() > 3 * starts.size()))
    starts = std::move(back);
  return starts;
}

// One row per ring, numbered from the top: reversed when the first ring looks lower than the last.
void rows_from_rings(const io::Scan& scan, const std::vector<std::size_t>& starts, RangeImage& image) {
  const auto& pts = scan.points;
  const std::size_t n = pts.size();
  const int rings = static_cast<int>(starts.size());
  image.ring_ordered = true;
  image.rows = rings;
  auto mean_elevation = [&](std::size_t b, std::size_t e) {
    double s = 0.0;
    for (std::size_t i = b; i < e; ++i) s += elevation(pts[i]);
    return s / static_cast<double>(std::max<std::size_t>(1, e - b));
  };
  const bool reverse = mean_elevation(0, starts.size() > 1 ? starts[1] : n) < mean_elevation(starts.back(), n);
  for (int r = 0; r < rings; ++r) {
    const std::size_t b = starts[static_cast<std::size_t>(r)];
    const std::size_t e = r + 1 < rings ? starts[static_cast<std::size_t>(r) + 1] : n;
    const auto row = static_cast<std::uint16_t>(reverse ? rings - 1 - r : r);
    std::fill(image.row.begin() + static_cast<std::ptrdiff_t>(b), image.row.begin() + static_cast<std::ptrdiff_t>(e),
              row);
  }
}

// fallback_rows equal elevation bins between the valid points' lowest and highest elevation.
void rows_from_elevation(const io::Scan& scan, const RangeImageConfig& config, RangeImage& image) {
  const auto& pts = scan.points;
  const std::size_t n = pts.size();
  image.ring_ordered = false;
  image.rows = std::max(1, config.fallback_rows);
  float lo = std::numeric_limits<float>::max();
  float hi = std::numeric_limits<float>::lowest();
  thread_local std::vector<float> el;
  el.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    el[i] = elevation(pts[i]);
    if (image.valid[i] != 0U) {
      lo = std::min(lo, el[i]);
      hi = std::max(hi, el[i]);
    }
  }
  const float scale = hi > lo ? static_cast<float>(image.rows) / (hi - lo) : 0.0F;
  for (std::size_t i = 0; i < n; ++i) {
    if (image.valid[i] == 0U) continue;
    const int r = static_cast<int>((hi - el[i]) * scale);
    image.row[i] = static_cast<std::uint16_t>(std::clamp(r, 0, image.rows - 1));
  }
}

// Each pixel keeps the first valid point (scan order) that falls into it.
void fill_pixels(const io::Scan& scan, RangeImage& image) {
  const auto& pts = scan.points;
  image.pixels.assign(static_cast<std::size_t>(image.rows) * static_cast<std::size_t>(image.columns),
                      RangeImage::Cell{});
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (image.valid[i] == 0U) continue;
    auto& px =
        image
            .pixels[static_cast<std::size_t>(image.row[i]) * static_cast<std::size_t>(image.columns) + image.column[i]];
    if (px.index < 0) px = {pts[i].x, pts[i].y, pts[i].z, static_cast<std::int32_t>(i)};
  }
}

}  // namespace

RangeImage build_range_image(const io::Scan& scan, const RangeImageConfig& config) {
  RangeImage image;
  build_range_image(scan, config, image);
  return image;
}

void build_range_image(const io::Scan& scan, const RangeImageConfig& config, RangeImage& image) {
  const std::size_t n = scan.points.size();
  image.columns = config.columns;
  image.row.assign(n, 0);
  image.column.assign(n, 0);
  image.range.resize(n);
  image.valid.resize(n);
  image.pixels.clear();
  set_range_and_column(scan, config, image);
  const std::vector<std::size_t> starts = ring_starts(scan, config);
  if (plausible_rings(starts.size(), config)) {
    rows_from_rings(scan, starts, image);
  } else {
    rows_from_elevation(scan, config, image);
  }
  fill_pixels(scan, image);
}

}  // namespace debias::cloud
