#pragma once
// A minimal SVG canvas and a 2-D axes panel for the report plots (private to eval).
#include <string>
#include <utility>
#include <vector>

namespace debias::eval::svg {

/// A colour-blind-safe palette (Okabe-Ito) with black first for the reference trajectory.
const std::string& colour(std::size_t i);

struct Range {
  double lo = 0, hi = 0;
  bool empty = true;
  void include(double v);
  /// Widens a degenerate range and adds `margin` (fraction of the span) on both sides.
  void pad(double margin);
  [[nodiscard]] double span() const { return hi - lo; }
};

/// Round tick positions (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target);
/// Tick label with as many decimals as the step needs.
std::string tick_label(double v, double step);
/// Escapes &, <, > and quotes for SVG text.
std::string escape(const std::string& s);

class Canvas {
 public:
  Canvas(double width, double height);
  void rect(double x, double y, double w, double h, const std::string& fill, const std::string& stroke = "none");
  void line(double x0, double y0, double x1, double y1, const std::string& stroke, double width = 1,
            const std::string& dash = "");
  /// A polyline in pixel coordinates; points closer than 0.4 px to the last kept one are dropped.
  void polyline(const std::vector<std::pair<double, double>>& pts, const std::string& stroke, double width,
                const std::string& dash = "");
  void circle(double x, double y, double r, const std::string& fill, const std::string& stroke = "none");
  void text(double x, double y, const std::string& s, double size, const std::string& anchor = "start",
            double rotate = 0, const std::string& weight = "normal", const std::string& fill = "#222");
  void raw(const std::string& s) { body_ += s; }
  [[nodiscard]] std::string str() const;
  void save(const std::string& path) const;

 private:
  double w_, h_;
  std::string body_;
};

/// A plot area at (x, y) of size w x h pixels showing data ranges xr, yr.
struct PlotArea {
  double x = 0, y = 0, w = 0, h = 0;
  Range xr, yr;
  [[nodiscard]] double px(double v) const { return x + (v - xr.lo) / xr.span() * w; }
  [[nodiscard]] double py(double v) const { return y + h - (v - yr.lo) / yr.span() * h; }
  /// Expands the data ranges so that one data unit has the same pixel length on both axes.
  void equal_aspect();
  /// Frame, grid, ticks, tick labels, axis labels and panel title. Ticks given explicitly
  /// (non-empty) replace the automatic x ticks.
  void draw_axes(Canvas& c, const std::string& xlabel, const std::string& ylabel, const std::string& title,
                 const std::vector<double>& xticks = {}) const;
  /// Clip path id for drawing inside the panel (defined by draw_axes).
  [[nodiscard]] std::string clip_id() const;
};

struct LegendEntry {
  std::string label, colour, dash;
  bool marker = false;
};
/// Width in pixels of the legend box for these entries.
double legend_width(const std::vector<LegendEntry>& entries);
/// A boxed legend with its top-left corner at (x, y).
void legend(Canvas& c, double x, double y, const std::vector<LegendEntry>& entries);

}  // namespace debias::eval::svg
