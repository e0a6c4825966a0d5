#include "svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "debias/base/text_file.hpp"

namespace debias::eval::svg {

const std::string& colour(std::size_t i) {
  static const std::vector<std::string> palette{"#000000", "#0072B2", "#D55E00", "#009E73",
                                                "#CC79A7", "#E69F00", "#56B4E9", "#F0E442"};
  return palette[i % palette.size()];
}

void Range::include(double v) {
  if (!std::isfinite(v)) return;
  if (empty) {
    lo = hi = v;
    empty = false;
  } else {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}

void Range::pad(double margin) {
  if (empty) {
    lo = 0;
    hi = 1;
    empty = false;
  }
  if (span() <= 0) {
    const double d = std::max(1e-3, std::abs(lo) * 0.05);
    lo -= d;
    hi += d;
  }
  const double m = span() * margin;
  lo -= m;
  hi += m;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * mag >= raw) {
      step = f * mag;
      break;
    }
  // Integer multiples of the step, so that labels do not drift with repeated addition.
  const auto first = static_cast<long long>(std::ceil(lo / step - 1e-9));
  const auto last = static_cast<long long>(std::floor(hi / step + 1e-9));
  for (long long k = first; k <= last; ++k) ticks.push_back(static_cast<double>(k) * step);
  return ticks;
}

std::string tick_label(double v, double step) {
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", v, std::max(0, decimals));
}

std::string escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

Canvas::Canvas(double width, double height) : w_(width), h_(height) {}

void Canvas::rect(double x, double y, double w, double h, const std::string& fill, const std::string& stroke) {
  body_ +=
      fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\" stroke=\"{}\"/>\n", x,
                  y, w, h, fill, stroke);
}

void Canvas::line(double x0, double y0, double x1, double y1, const std::string& stroke, double width,
                  const std::string& dash) {
  body_ += fmt::format(
      "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n", x0, y0,
      x1, y1, stroke, width, dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", dash));
}

void Canvas::polyline(const std::vector<std::pair<double, double>>& pts, const std::string& stroke, double width,
                      const std::string& dash) {
  if (pts.empty()) return;
  std::string p;
  double lx = 0, ly = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto [x, y] = pts[i];
    // Thousands of poses map onto a few hundred pixels; dropping sub-pixel steps keeps the file
    // small without a visible change. The last point is always kept.
    if (i > 0 && i + 1 < pts.size() && std::hypot(x - lx, y - ly) < 0.4) continue;
    p += fmt::format("{:.1f},{:.1f} ", x, y);
    lx = x;
    ly = y;
  }
  body_ += fmt::format(
      "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" "
      "stroke-linecap=\"round\"{}/>\n",
      p, stroke, width, dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", dash));
}

void Canvas::circle(double x, double y, double r, const std::string& fill, const std::string& stroke) {
  body_ +=
      fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{}\" fill=\"{}\" stroke=\"{}\"/>\n", x, y, r, fill, stroke);
}

void Canvas::text(double x, double y, const std::string& s, double size, const std::string& anchor, double rotate,
                  const std::string& weight, const std::string& fill) {
  const std::string rot = rotate == 0 ? "" : fmt::format(" transform=\"rotate({} {:.1f} {:.1f})\"", rotate, x, y);
  body_ += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"{}\" font-weight=\"{}\" "
      "fill=\"{}\"{}>{}</text>\n",
      x, y, size, anchor, weight, fill, rot, escape(s));
}

std::string Canvas::str() const {
  return fmt::format(
             "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
             "font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
             w_, h_) +
         body_ + "</svg>\n";
}

void Canvas::save(const std::string& path) const { base::write_file_atomically(path, str()); }

void PlotArea::equal_aspect() {
  const double sx = w / xr.span(), sy = h / yr.span();
  const double s = std::min(sx, sy);  // pixels per data unit
  const double cx = 0.5 * (xr.lo + xr.hi), cy = 0.5 * (yr.lo + yr.hi);
  xr.lo = cx - 0.5 * w / s;
  xr.hi = cx + 0.5 * w / s;
  yr.lo = cy - 0.5 * h / s;
  yr.hi = cy + 0.5 * h / s;
}

std::string PlotArea::clip_id() const { return fmt::format("clip_{:.0f}_{:.0f}", x, y); }

void PlotArea::draw_axes(Canvas& c, const std::string& xlabel, const std::string& ylabel, const std::string& title,
                         const std::vector<double>& xticks_given) const {
  c.raw(fmt::format(
      "<clipPath id=\"{}\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\"/></clipPath>\n",
      clip_id(), x, y, w, h));
  c.rect(x, y, w, h, "#fbfbfb", "none");
  const int nx = std::max(2, static_cast<int>(w / 90)), ny = std::max(2, static_cast<int>(h / 60));
  // A coarse step can leave a single tick inside a short axis; ask for more until there are three.
  auto ticks = [](double lo, double hi, int n) {
    std::vector<double> t = nice_ticks(lo, hi, n);
    for (int k = 2 * n; t.size() < 3 && k <= 64; k *= 2) t = nice_ticks(lo, hi, k);
    return t;
  };
  const std::vector<double> xt = xticks_given.empty() ? ticks(xr.lo, xr.hi, nx) : xticks_given;
  const std::vector<double> yt = ticks(yr.lo, yr.hi, ny);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double v : xt) {
    if (v < xr.lo || v > xr.hi) continue;
    c.line(px(v), y, px(v), y + h, "#e3e3e3", 1);
    c.line(px(v), y + h, px(v), y + h + 5, "#444", 1);
    c.text(px(v), y + h + 19, tick_label(v, xstep), 12, "middle");
  }
  for (double v : yt) {
    c.line(x, py(v), x + w, py(v), "#e3e3e3", 1);
    c.line(x - 5, py(v), x, py(v), "#444", 1);
    c.text(x - 8, py(v) + 4, tick_label(v, ystep), 12, "end");
  }
  c.rect(x, y, w, h, "none", "#444");
  c.text(x + w / 2, y + h + 40, xlabel, 13, "middle");
  c.text(x - 52, y + h / 2, ylabel, 13, "middle", -90);
  c.text(x, y - 10, title, 14, "start", 0, "bold");
}

double legend_width(const std::vector<LegendEntry>& entries) {
  std::size_t longest = 0;
  for (const auto& e : entries) longest = std::max(longest, e.label.size());
  return 46 + 6.8 * static_cast<double>(longest);  // 12 px Helvetica averages under 7 px a glyph
}

void legend(Canvas& c, double x, double y, const std::vector<LegendEntry>& entries) {
  const double w = legend_width(entries), h = 8 + 20.0 * static_cast<double>(entries.size());
  c.raw(
      fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"white\" "
                  "fill-opacity=\"0.9\" stroke=\"#bbb\" rx=\"3\"/>\n",
                  x, y, w, h));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double yy = y + 14 + 20.0 * static_cast<double>(i);
    c.line(x + 8, yy, x + 32, yy, entries[i].colour, 2.2, entries[i].dash);
    if (entries[i].marker) c.circle(x + 20, yy, 3.5, entries[i].colour);
    c.text(x + 38, yy + 4, entries[i].label, 12);
  }
}

}  // namespace debias::eval::svg
