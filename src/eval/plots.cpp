// Trajectory and segment-error figures (SVG).
#include "debias/eval/plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "svg.hpp"

namespace debias::eval {

namespace {

struct Axes2 {
  double horizontal, forward, up;
};

// Top-view and height coordinates of a pose position in the plot's frame convention.
Axes2 plot_coords(const geometry::Mat4& T, PoseFrame frame) {
  const double x = T(0, 3), y = T(1, 3), z = T(2, 3);
  if (frame == PoseFrame::camera) return {x, z, -y};
  return {-y, x, z};  // velodyne: right = -y, forward = x, up = z
}

std::string dash_of(std::size_t i) { return i == 0 ? "" : (i % 2 == 0 ? "6 3" : ""); }

void prepare(const fs::path& path) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
}

// Distance travelled up to each pose.
std::vector<double> path_lengths(const Trajectory& poses) {
  std::vector<double> dist(poses.size(), 0.0);
  for (std::size_t k = 1; k < poses.size(); ++k)
    dist[k] = dist[k - 1] + (poses[k].block<3, 1>(0, 3) - poses[k - 1].block<3, 1>(0, 3)).norm();
  return dist;
}

struct PlotCoords {
  std::vector<std::vector<Axes2>> points;  ///< per trajectory, per pose
  svg::Range horizontal, forward, up;      ///< over all of them
};

PlotCoords trajectory_coords(const std::vector<LabelledTrajectory>& trajectories, PoseFrame frame) {
  PlotCoords out;
  for (const LabelledTrajectory& t : trajectories) {
    std::vector<Axes2> cs;
    cs.reserve(t.poses.size());
    for (const auto& T : t.poses) {
      cs.push_back(plot_coords(T, frame));
      out.horizontal.include(cs.back().horizontal);
      out.forward.include(cs.back().forward);
      out.up.include(cs.back().up);
    }
    out.points.push_back(std::move(cs));
  }
  return out;
}

// Trajectory i in the top view and in the height profile (against `along`), each clipped to its area.
void draw_trajectory(svg::Canvas& c, const svg::PlotArea& top, const svg::PlotArea& prof, const std::vector<Axes2>& cs,
                     const std::vector<double>& along, std::size_t i) {
  std::vector<std::pair<double, double>> tp, hp;
  tp.reserve(cs.size());
  hp.reserve(cs.size());
  for (std::size_t k = 0; k < cs.size(); ++k) {
    tp.emplace_back(top.px(cs[k].horizontal), top.py(cs[k].forward));
    hp.emplace_back(prof.px(along[k]), prof.py(cs[k].up));
  }
  const std::string& col = svg::colour(i);
  const double width = i == 0 ? 2.0 : 1.6;
  c.raw(fmt::format("<g clip-path=\"url(#{})\">\n", top.clip_id()));
  c.polyline(tp, col, width, dash_of(i));
  c.raw("</g>\n");
  c.raw(fmt::format("<g clip-path=\"url(#{})\">\n", prof.clip_id()));
  c.polyline(hp, col, width, dash_of(i));
  c.raw("</g>\n");
}

}  // namespace

void write_trajectory_svg(const fs::path& path, const std::vector<LabelledTrajectory>& trajectories,
                          const std::string& title, PoseFrame frame) {
  if (trajectories.empty() || trajectories.front().poses.empty())
    throw std::invalid_argument("write_trajectory_svg: nothing to plot for " + path.string());
  // Distance along the first trajectory gives the height profile a shared x axis; trajectories
  // with another frame count fall back to their own path length.
  const Trajectory& ref = trajectories.front().poses;
  const std::vector<double> dist = path_lengths(ref);
  std::vector<std::vector<double>> along;
  for (const LabelledTrajectory& t : trajectories)
    along.push_back(t.poses.size() == ref.size() ? dist : path_lengths(t.poses));

  PlotCoords coords = trajectory_coords(trajectories, frame);
  coords.horizontal.pad(0.04);
  coords.forward.pad(0.04);
  // The top view's height follows the data's aspect ratio (within limits), so a straight drive
  // does not leave most of the figure empty.
  const double W = 900, left = 80, right = 30, pw = W - left - right, prof_h = 200;
  const double top_h = std::clamp(pw * coords.forward.span() / coords.horizontal.span(), 260.0, 720.0);
  svg::Canvas c(W, 50 + top_h + 70 + prof_h + 60);
  c.text(W / 2, 26, title, 17, "middle", 0, "bold");
  svg::PlotArea top{left, 60, pw, top_h, coords.horizontal, coords.forward};
  svg::PlotArea prof{left, 60 + top_h + 70, pw, prof_h, {}, coords.up};
  for (const auto& a : along) prof.xr.include(a.back());
  prof.xr.include(0);
  top.equal_aspect();
  prof.xr.pad(0.0);
  prof.yr.pad(0.08);

  const std::string axis_h = frame == PoseFrame::camera ? "x (m)" : "-y (m)";
  const std::string axis_f = frame == PoseFrame::camera ? "z (m)" : "x (m)";
  const std::string axis_u = frame == PoseFrame::camera ? "height −y (m)" : "height z (m)";
  top.draw_axes(c, axis_h, axis_f, "Top view (equal scale)");
  prof.draw_axes(c, "distance along " + trajectories.front().label + " (m)", axis_u, "Height profile");

  std::vector<svg::LegendEntry> entries;
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    draw_trajectory(c, top, prof, coords.points[i], along[i], i);
    entries.push_back({trajectories[i].label, svg::colour(i), dash_of(i), false});
  }
  // Start and end of the reference, so the direction of travel is clear.
  const auto& r0 = coords.points.front().front();
  const auto& r1 = coords.points.front().back();
  c.circle(top.px(r0.horizontal), top.py(r0.forward), 5, "#2ca02c", "white");
  c.circle(top.px(r1.horizontal), top.py(r1.forward), 5, "#d62728", "white");
  entries.push_back({"start", "#2ca02c", "", true});
  entries.push_back({"end", "#d62728", "", true});
  svg::legend(c, top.x + 10, top.y + 10, entries);
  prepare(path);
  c.save(path.string());
}

void write_segment_error_svg(const fs::path& path, const std::vector<LabelledLengthErrors>& runs,
                             const std::string& title) {
  if (runs.empty()) throw std::invalid_argument("write_segment_error_svg: nothing to plot for " + path.string());
  const double W = 960, H = 420, pw = 360, ph = 280;
  svg::Canvas c(W, H);
  c.text(W / 2, 26, title, 17, "middle", 0, "bold");
  svg::PlotArea pt{90, 70, pw, ph, {}, {}};
  svg::PlotArea pr{90 + pw + 100, 70, pw, ph, {}, {}};
  std::vector<double> xt;
  for (const auto& run : runs)
    for (const LengthMetrics& l : run.per_length) {
      pt.xr.include(l.length_m);
      pr.xr.include(l.length_m);
      if (l.segments == 0) continue;
      pt.yr.include(l.t_err_pct);
      pr.yr.include(l.r_err_deg_per_100m);
      if (std::find(xt.begin(), xt.end(), l.length_m) == xt.end()) xt.push_back(l.length_m);
    }
  std::sort(xt.begin(), xt.end());
  for (svg::PlotArea* p : {&pt, &pr}) {
    p->yr.include(0);  // errors start from zero so that runs compare by height
    p->xr.pad(0.06);
    p->yr.pad(0.0);
    p->yr.hi += 0.08 * p->yr.span();
  }
  pt.draw_axes(c, "segment length (m)", "translational error (%)", "Translation", xt);
  pr.draw_axes(c, "segment length (m)", "rotational error (deg/100 m)", "Rotation", xt);
  std::vector<svg::LegendEntry> entries;
  for (std::size_t run = 0; run < runs.size(); ++run) {
    // Colour 0 (black) is the ground truth's in the trajectory plot; runs start at colour 1 so
    // that "odometry" and "corrected" look the same in both figures.
    const std::size_t i = run + 1;
    const std::string& col = svg::colour(i);
    std::vector<std::pair<double, double>> lt, lr;
    for (const LengthMetrics& l : runs[run].per_length) {
      if (l.segments == 0 || !std::isfinite(l.t_err_pct)) continue;
      lt.emplace_back(pt.px(l.length_m), pt.py(l.t_err_pct));
      lr.emplace_back(pr.px(l.length_m), pr.py(l.r_err_deg_per_100m));
    }
    c.polyline(lt, col, 2, dash_of(i));
    c.polyline(lr, col, 2, dash_of(i));
    for (const auto& [x, y] : lt) c.circle(x, y, 3.5, col, "white");
    for (const auto& [x, y] : lr) c.circle(x, y, 3.5, col, "white");
    entries.push_back({runs[run].label, col, dash_of(i), true});
  }
  // Errors fall with segment length, so the top-right corner of the rotation panel is free.
  svg::legend(c, pr.x + pr.w - svg::legend_width(entries) - 8, pr.y + 8, entries);
  prepare(path);
  c.save(path.string());
}

}  // namespace debias::eval
