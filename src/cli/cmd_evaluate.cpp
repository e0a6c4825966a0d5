// `debias evaluate`: the KITTI odometry metric of result trajectories against ground truth, for
// one pair of files or for folders of sequences; table on stdout, metrics.json/md and plots.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debias/base/error.hpp"
#include "debias/eval/ground_truth_check.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/eval/plots.hpp"
#include "debias/eval/report.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/tum.hpp"

namespace debias::cli {
namespace {

namespace fs = std::filesystem;
using geometry::Trajectory;

struct EvaluateArgs {
  std::string gt, result, name, gt_frame = "camera", result_frame = "camera", calib;
  std::string gt_dir, result_dir, calib_dir, out, label = "result", format = "auto";
  double max_time_diff = 0.01;
  std::vector<std::string> sequences;
  bool no_plots = false;
  bool double_distances = false;
};

struct Pair {
  std::string name;
  fs::path gt, result, calib;  // calib empty when not needed
};

std::string in_quotes(const fs::path& p) { return "'" + p.string() + "'"; }

// Folder mode reads NN.txt, or NN.tum with --format tum (debias writes both).
std::string extension(const EvaluateArgs& a) { return a.format == "tum" ? ".tum" : ".txt"; }

bool needs_calib(const EvaluateArgs& a) { return a.gt_frame == "velodyne" || a.result_frame == "velodyne"; }

struct Loaded {
  Trajectory poses;
  std::vector<double> times;  // TUM only
};

Loaded load(const fs::path& file, const std::string& frame, const fs::path& calib, const std::string& format) {
  if (!fs::exists(file)) throw InputError("pose file " + in_quotes(file) + " does not exist");
  const bool tum = format == "tum" || (format == "auto" && io::detect_pose_format(file) == io::PoseFormat::kTum);
  Loaded out;
  if (tum) {
    io::StampedTrajectory t = io::read_tum(file);
    out.poses = std::move(t.poses);
    out.times = std::move(t.times);
  } else {
    out.poses = io::read_poses(file);
  }
  if (out.poses.empty()) throw InputError("pose file " + in_quotes(file) + " holds no poses");
  if (frame == "velodyne") out.poses = io::velodyne_to_camera(out.poses, io::read_calib(calib).Tr);
  return out;
}

// Two TUM files are paired by time (each result pose with the nearest ground-truth pose within
// max_diff, as evo associates); otherwise pose k with pose k.
std::pair<Trajectory, Trajectory> associate(const Pair& p, Loaded gt, Loaded result, double max_diff) {
  if (gt.times.empty() || result.times.empty()) {
    if (gt.poses.size() != result.poses.size())
      throw InputError(fmt::format("sequence {}: ground truth {} has {} poses but result {} has {}", p.name,
                                   in_quotes(p.gt), gt.poses.size(), in_quotes(p.result), result.poses.size()));
    return {std::move(gt.poses), std::move(result.poses)};
  }
  const std::vector<long> match = io::associate_by_time(gt.times, result.times, max_diff);
  Trajectory g, r;
  long last = -1;
  for (std::size_t k = 0; k < match.size(); ++k) {
    if (match[k] < 0 || match[k] == last) continue;
    last = match[k];
    g.push_back(gt.poses[static_cast<std::size_t>(match[k])]);
    r.push_back(result.poses[k]);
  }
  if (g.size() < 2)
    throw InputError(
        fmt::format("sequence {}: only {} of the {} poses of {} have a ground-truth pose in {} within {} s", p.name,
                    g.size(), result.poses.size(), in_quotes(p.result), in_quotes(p.gt), max_diff));
  if (g.size() < result.poses.size())
    spdlog::warn("evaluate: {} of the {} poses of {} have a ground-truth pose within {} s; the others are left out",
                 g.size(), result.poses.size(), in_quotes(p.result), max_diff);
  return {std::move(g), std::move(r)};
}

std::vector<Pair> collect_pairs(const EvaluateArgs& a) {
  std::vector<Pair> pairs;
  if (!a.gt.empty()) {
    const std::string name = a.name.empty() ? fs::path(a.result).stem().string() : a.name;
    pairs.push_back({name, a.gt, a.result, a.calib});
    return pairs;
  }
  if (!fs::is_directory(a.gt_dir)) throw InputError("--gt-dir " + in_quotes(a.gt_dir) + " is not a folder");
  if (!fs::is_directory(a.result_dir)) throw InputError("--result-dir " + in_quotes(a.result_dir) + " is not a folder");
  std::vector<std::string> names = a.sequences;
  if (names.empty()) {
    for (const auto& e : fs::directory_iterator(a.result_dir))
      if (e.is_regular_file() && e.path().extension() == extension(a)) {
        if (fs::exists(fs::path(a.gt_dir) / e.path().filename()))
          names.push_back(e.path().stem().string());
        else
          spdlog::warn("evaluate: no ground truth for {} in {}, skipped", e.path().filename().string(), a.gt_dir);
      }
    std::sort(names.begin(), names.end());
    if (names.empty())
      throw InputError("no result in " + in_quotes(a.result_dir) + " has a ground-truth file of the same name in " +
                       in_quotes(a.gt_dir));
  }
  for (const std::string& n : names) {
    Pair p{n, fs::path(a.gt_dir) / (n + extension(a)), fs::path(a.result_dir) / (n + extension(a)), {}};
    for (const fs::path& f : {p.gt, p.result})
      if (!fs::exists(f)) throw InputError("sequence " + n + ": missing pose file " + in_quotes(f));
    if (needs_calib(a)) p.calib = a.calib.empty() ? fs::path(a.calib_dir) / n / "calib.txt" : fs::path(a.calib);
    pairs.push_back(p);
  }
  return pairs;
}

void validate(const EvaluateArgs& a) {
  const bool single = !a.gt.empty() || !a.result.empty();
  const bool folder = !a.gt_dir.empty() || !a.result_dir.empty();
  if (single == folder) throw InputError("evaluate: give either --gt and --result, or --gt-dir and --result-dir");
  if (single && (a.gt.empty() || a.result.empty())) throw InputError("evaluate: --gt and --result go together");
  if (folder && (a.gt_dir.empty() || a.result_dir.empty()))
    throw InputError("evaluate: --gt-dir and --result-dir go together");
  if (single && !a.sequences.empty()) throw InputError("evaluate: --sequences needs --gt-dir/--result-dir");
  if (needs_calib(a) && a.calib.empty() && (single || a.calib_dir.empty()))
    throw InputError("evaluate: velodyne-frame poses need --calib (or --calib-dir in folder mode)");
}

std::string safe_file_name(std::string s) {
  for (char& ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) ch = '_';
  return s;
}

void run_evaluate(const EvaluateArgs& a) {
  validate(a);
  eval::MetricOptions options;
  options.float_distances = !a.double_distances;
  std::vector<eval::SequenceMetrics> metrics;
  std::vector<std::pair<Trajectory, Trajectory>> trajectories;
  std::string fills;
  for (const Pair& p : collect_pairs(a)) {
    auto [gt, result] = associate(p, load(p.gt, a.gt_frame, p.calib, a.format),
                                  load(p.result, a.result_frame, p.calib, a.format), a.max_time_diff);
    for (const auto& r : eval::find_repeated_motion(gt)) {
      spdlog::warn(
          "evaluate: ground truth {} repeats one motion over frames {}..{} (a constant-velocity fill, not "
          "a measurement)",
          in_quotes(p.gt), r.first_frame, r.last_frame);
      fills += fmt::format("{}{}: frames {}..{}", fills.empty() ? "" : "; ", p.name, r.first_frame, r.last_frame);
    }
    metrics.push_back(eval::evaluate_sequence(p.name, gt, result, options));
    spdlog::debug("evaluate: {} ({} frames, {} segments)", p.name, gt.size(), metrics.back().segments.size());
    if (!a.out.empty() && !a.no_plots) trajectories.emplace_back(std::move(gt), std::move(result));
  }
  const eval::Totals totals = eval::pool(metrics, options);
  std::fputs(eval::format_metrics_table(metrics, totals).c_str(), stdout);
  if (a.out.empty()) return;

  const fs::path out = a.out;
  fs::create_directories(out);
  eval::ReportMeta meta;
  meta.options = options;
  meta.notes.emplace_back("ground truth", a.gt.empty() ? a.gt_dir : a.gt);
  meta.notes.emplace_back("result", a.result.empty() ? a.result_dir : a.result);
  meta.notes.emplace_back("pose frames", "ground truth " + a.gt_frame + ", result " + a.result_frame +
                                             " (evaluated in the camera-0 frame)");
  if (!fills.empty()) meta.notes.emplace_back("ground truth fills (one motion repeated)", fills);
  eval::write_metrics_json(out / "metrics.json", metrics, totals, meta);
  eval::write_metrics_md(out / "metrics.md", metrics, totals, meta);
  if (!a.no_plots) {
    for (std::size_t i = 0; i < metrics.size(); ++i)
      eval::write_trajectory_svg(out / ("trajectory_" + safe_file_name(metrics[i].name) + ".svg"),
                                 {{"ground truth", trajectories[i].first}, {a.label, trajectories[i].second}},
                                 fmt::format("Sequence {}: t_err {:.3f} %, r_err {:.3f} deg/100 m", metrics[i].name,
                                             metrics[i].metrics.t_err_pct, metrics[i].metrics.r_err_deg_per_100m));
    std::vector<eval::LabelledLengthErrors> lines;
    if (metrics.size() > 1) lines.push_back({"all sequences (devkit total)", totals.per_length});
    for (const auto& m : metrics) lines.push_back({m.name, m.per_length});
    if (totals.pooled.segments > 0)
      eval::write_segment_error_svg(out / "segment_errors.svg", lines, "Error against segment length");
  }
  spdlog::info("evaluate: wrote metrics.json, metrics.md{} to {}", a.no_plots ? "" : " and plots", out.string());
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand(
      "evaluate", "KITTI odometry metric (devkit definition) of result trajectories against ground truth");
  cmd->add_option("--gt", args->gt, "ground-truth poses (KITTI or TUM format)");
  cmd->add_option("--result", args->result,
                  "result poses (KITTI: as many as the ground truth; TUM: associated with a TUM ground truth by time)");
  cmd->add_option("--format", args->format, "pose file format: auto (told by the lines), kitti or tum")
      ->check(CLI::IsMember({"auto", "kitti", "tum"}))
      ->capture_default_str();
  cmd->add_option("--max-time-diff", args->max_time_diff,
                  "TUM pairs: the largest time difference of an associated pose pair [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--name", args->name, "sequence name in the report (default: the result's file stem)");
  cmd->add_option("--gt-dir", args->gt_dir, "folder of ground-truth NN.txt (NN.tum with --format tum; folder mode)");
  cmd->add_option("--result-dir", args->result_dir, "folder of result NN.txt (NN.tum with --format tum; folder mode)");
  cmd->add_option("--sequences", args->sequences, "sequences to evaluate in folder mode, e.g. 00,01 (default: all)")
      ->delimiter(',');
  cmd->add_option("--gt-frame", args->gt_frame, "frame of the ground-truth poses")
      ->check(CLI::IsMember({"camera", "velodyne"}))
      ->capture_default_str();
  cmd->add_option("--result-frame", args->result_frame, "frame of the result poses")
      ->check(CLI::IsMember({"camera", "velodyne"}))
      ->capture_default_str();
  cmd->add_option("--calib", args->calib, "calib.txt with Tr, for velodyne-frame poses");
  cmd->add_option("--calib-dir", args->calib_dir, "folder with NN/calib.txt (KITTI sequences/), folder mode");
  cmd->add_option("--out", args->out, "folder for metrics.json, metrics.md and the SVG plots");
  cmd->add_option("--label", args->label, "name of the result in plots")->capture_default_str();
  cmd->add_flag("--no-plots", args->no_plots, "write only metrics.json and metrics.md");
  cmd->add_flag("--double-distances", args->double_distances,
                "accumulate path length in double precision (the devkit uses float)");
  cmd->callback([args] { run_evaluate(*args); });
}

}  // namespace debias::cli
