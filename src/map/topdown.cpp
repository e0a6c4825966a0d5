#include "debias/map/topdown.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace debias::map {
namespace {

constexpr int kMargin = 12, kHeader = 30, kFooter = 44, kGap = 12;
constexpr std::uint8_t kBackground = 24;

double quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// A round scale-bar length (1, 2, 5 x 10^n m) near a fifth of the panel width.
double nice_length(double width_m) {
  const double target = width_m / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-3))));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

}  // namespace

void height_colour(double t, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b) {
  static constexpr std::array<std::array<double, 3>, 5> stops = {
      {{40, 60, 200}, {0, 190, 230}, {40, 200, 60}, {245, 220, 0}, {230, 40, 30}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4.0;
  const auto i = std::min<std::size_t>(3, static_cast<std::size_t>(t));
  const double f = t - static_cast<double>(i);
  auto mix = [&](std::size_t c) {
    return static_cast<std::uint8_t>(std::lround(stops[i][c] * (1 - f) + stops[i + 1][c] * f));
  };
  r = mix(0);
  g = mix(1);
  b = mix(2);
}

void write_topdown_png(const std::filesystem::path& path, const std::vector<Panel>& panels,
                       const TopDownOptions& options) {
  // One extent and one height scale for every panel, so they compare pixel for pixel.
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0, smallest = x0;
  std::vector<float> heights;
  for (const Panel& p : panels) {
    for (const Voxel& v : p.voxels) {
      x0 = std::min<double>(x0, v.centre.x() - v.size / 2);
      x1 = std::max<double>(x1, v.centre.x() + v.size / 2);
      y0 = std::min<double>(y0, v.centre.y() - v.size / 2);
      y1 = std::max<double>(y1, v.centre.y() + v.size / 2);
      smallest = std::min<double>(smallest, v.size);
      heights.push_back(v.centre.z());
    }
  }
  if (heights.empty()) x0 = y0 = 0, x1 = y1 = 1, smallest = 0.2;
  double px = options.pixel_size > 0 ? options.pixel_size : smallest;
  const double span = std::max(x1 - x0, y1 - y0);
  px = std::max(px, span / std::max(options.max_panel_pixels, 16));
  const int pw = std::max(1, static_cast<int>(std::ceil((x1 - x0) / px)));
  const int ph = std::max(1, static_cast<int>(std::ceil((y1 - y0) / px)));
  const double zlo = quantile(heights, options.z_low_quantile);
  double zhi = quantile(heights, options.z_high_quantile);
  if (zhi <= zlo) zhi = zlo + 1.0;

  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  const int width = std::max(2 * kMargin + n * pw + (n - 1) * kGap, 2 * kMargin + 420);
  const int height = kHeader + ph + kFooter;
  RgbImage img(width, height, kBackground);

  std::vector<float> top(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph));
  for (int k = 0; k < static_cast<int>(panels.size()); ++k) {
    const Panel& p = panels[static_cast<std::size_t>(k)];
    const int ox = kMargin + k * (pw + kGap);
    std::fill(top.begin(), top.end(), -std::numeric_limits<float>::infinity());
    for (const Voxel& v : p.voxels) {
      // Columns covered by the voxel (at least the one its centre falls in).
      const int cx0 = std::clamp(static_cast<int>(std::floor((v.centre.x() - v.size / 2 - x0) / px + 1e-6)), 0, pw - 1);
      const int cx1 =
          std::clamp(static_cast<int>(std::ceil((v.centre.x() + v.size / 2 - x0) / px - 1e-6)) - 1, cx0, pw - 1);
      const int cy0 = std::clamp(static_cast<int>(std::floor((v.centre.y() - v.size / 2 - y0) / px + 1e-6)), 0, ph - 1);
      const int cy1 =
          std::clamp(static_cast<int>(std::ceil((v.centre.y() + v.size / 2 - y0) / px - 1e-6)) - 1, cy0, ph - 1);
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx) {
          float& t = top[static_cast<std::size_t>(cy) * static_cast<std::size_t>(pw) + static_cast<std::size_t>(cx)];
          t = std::max(t, v.centre.z());
        }
    }
    for (int cy = 0; cy < ph; ++cy)
      for (int cx = 0; cx < pw; ++cx) {
        const float z = top[static_cast<std::size_t>(cy) * static_cast<std::size_t>(pw) + static_cast<std::size_t>(cx)];
        const int ix = ox + cx, iy = kHeader + (ph - 1 - cy);  // world +y up in the picture
        if (!std::isfinite(z)) {
          img.set(ix, iy, 40, 40, 40);
          continue;
        }
        std::uint8_t r, g, b;
        height_colour((z - zlo) / (zhi - zlo), r, g, b);
        img.set(ix, iy, r, g, b);
      }
    img.text(ox, 8, p.label, 2, 235, 235, 235);
  }

  // Footer: height colour bar and a scale bar.
  const int fy = kHeader + ph + 10;
  img.text(kMargin, fy + 4, fmt::format("Z {:.1f} M", zlo), 1, 220, 220, 220);
  const int bar_x = kMargin + 70, bar_w = 160;
  for (int i = 0; i < bar_w; ++i) {
    std::uint8_t r, g, b;
    height_colour(static_cast<double>(i) / (bar_w - 1), r, g, b);
    for (int j = 0; j < 12; ++j) img.set(bar_x + i, fy + j, r, g, b);
  }
  img.text(bar_x + bar_w + 6, fy + 4, fmt::format("{:.1f} M", zhi), 1, 220, 220, 220);
  const double len = nice_length(pw * px);
  const int len_px = static_cast<int>(std::lround(len / px));
  const int sx = bar_x + bar_w + 70;
  for (int i = 0; i < len_px; ++i)
    for (int j = 0; j < 3; ++j) img.set(sx + i, fy + 5 + j, 235, 235, 235);
  img.text(sx + len_px + 6, fy + 4, fmt::format("{:g} M   {:.2f} M/PX", len, px), 1, 220, 220, 220);
  write_png(path, img);
}

}  // namespace debias::map
