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

namespace {

/// The extent, pixel size and height scale shared by every panel.
struct Frame {
  double x0 = 0, y0 = 0, px = 0;  ///< lower corner (m) and pixel size (m)
  int pw = 1, ph = 1;             ///< panel size in pixels
  double zlo = 0, zhi = 1;        ///< heights mapped to the ends of the colour scale
};

// One extent and one height scale for every panel, so they compare pixel for pixel.
Frame common_frame(const std::vector<Panel>& panels, const TopDownOptions& options) {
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
  Frame f;
  f.x0 = x0;
  f.y0 = y0;
  double px = options.pixel_size > 0 ? options.pixel_size : smallest;
  const double span = std::max(x1 - x0, y1 - y0);
  f.px = px = std::max(px, span / std::max(options.max_panel_pixels, 16));
  f.pw = std::max(1, static_cast<int>(std::ceil((x1 - x0) / px)));
  f.ph = std::max(1, static_cast<int>(std::ceil((y1 - y0) / px)));
  f.zlo = quantile(heights, options.z_low_quantile);
  f.zhi = quantile(heights, options.z_high_quantile);
  if (f.zhi <= f.zlo) f.zhi = f.zlo + 1.0;
  return f;
}

// The highest voxel centre over each pixel of the panel (-inf where there is none).
void highest_voxels(const Panel& p, const Frame& f, std::vector<float>& top) {
  const int pw = f.pw, ph = f.ph;
  const double x0 = f.x0, y0 = f.y0, px = f.px;
  top.assign(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph), -std::numeric_limits<float>::infinity());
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
}

// The panel's heights in colour from column ox, world +y up; pixels without a voxel dark grey.
void draw_heights(RgbImage& img, const std::vector<float>& top, const Frame& f, int ox) {
  for (int cy = 0; cy < f.ph; ++cy)
    for (int cx = 0; cx < f.pw; ++cx) {
      const float z = top[static_cast<std::size_t>(cy) * static_cast<std::size_t>(f.pw) + static_cast<std::size_t>(cx)];
      const int ix = ox + cx, iy = kHeader + (f.ph - 1 - cy);
      if (!std::isfinite(z)) {
        img.set(ix, iy, 40, 40, 40);
        continue;
      }
      std::uint8_t r, g, b;
      height_colour((z - f.zlo) / (f.zhi - f.zlo), r, g, b);
      img.set(ix, iy, r, g, b);
    }
}

// Footer: height colour bar and a scale bar.
void draw_footer(RgbImage& img, const Frame& f) {
  const int fy = kHeader + f.ph + 10;
  img.text(kMargin, fy + 4, fmt::format("Z {:.1f} M", f.zlo), 1, 220, 220, 220);
  const int bar_x = kMargin + 70, bar_w = 160;
  for (int i = 0; i < bar_w; ++i) {
    std::uint8_t r, g, b;
    height_colour(static_cast<double>(i) / (bar_w - 1), r, g, b);
    for (int j = 0; j < 12; ++j) img.set(bar_x + i, fy + j, r, g, b);
  }
  img.text(bar_x + bar_w + 6, fy + 4, fmt::format("{:.1f} M", f.zhi), 1, 220, 220, 220);
  const double len = nice_length(f.pw * f.px);
  const int len_px = static_cast<int>(std::lround(len / f.px));
  const int sx = bar_x + bar_w + 70;
  for (int i = 0; i < len_px; ++i)
    for (int j = 0; j < 3; ++j) img.set(sx + i, fy + 5 + j, 235, 235, 235);
  img.text(sx + len_px + 6, fy + 4, fmt::format("{:g} M   {:.2f} M/PX", len, f.px), 1, 220, 220, 220);
}

}  // namespace

void write_topdown_png(const std::filesystem::path& path, const std::vector<Panel>& panels,
                       const TopDownOptions& options) {
  const Frame f = common_frame(panels, options);
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  const int width = std::max(2 * kMargin + n * f.pw + (n - 1) * kGap, 2 * kMargin + 420);
  const int height = kHeader + f.ph + kFooter;
  RgbImage img(width, height, kBackground);
  std::vector<float> top;
  for (int k = 0; k < static_cast<int>(panels.size()); ++k) {
    const Panel& p = panels[static_cast<std::size_t>(k)];
    const int ox = kMargin + k * (f.pw + kGap);
    highest_voxels(p, f, top);
    draw_heights(img, top, f, ox);
    img.text(ox, 8, p.label, 2, 235, 235, 235);
  }
  draw_footer(img, f);
  write_png(path, img);
}

}  // namespace debias::map
