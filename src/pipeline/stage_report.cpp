// report: the KITTI metric of the odometry and of its correction, as the paper's Table I.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <sstream>

#include <cmath>
#include <optional>

#include "debias/base/error.hpp"
#include "debias/base/text_file.hpp"
#include "debias/eval/ground_truth_check.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/eval/plots.hpp"
#include "debias/eval/report.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/store.hpp"
#include "debias/odometry/drive_check.hpp"
#include "debias/pipeline/stages.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

// Four decimals, or "n/a" where the devkit has no segment: percent, deg/100 m and cm alike.
std::string fixed4(double v) { return std::isfinite(v) ? fmt::format("{:.4f}", v) : "n/a"; }

double relative_change(double before, double after) {
  return before > 0 && std::isfinite(before) && std::isfinite(after) ? 100.0 * (after - before) / before : NAN;
}

/// What the report reads: each sequence's odometry and correction, and the cv stage.
Inputs report_inputs(const StageContext& ctx) {
  const Job& job = ctx.job;
  Inputs inputs;
  for (const auto& seq : ctx.with_ground_truth()) {
    const std::string& n = seq->name();
    inputs.add_file(n + "/odometry", stage_file(job, n, kOdometry), kOdometry, "run `debias odometry` first");
    inputs.add(n + "/corrected", identity_or_none(stage_file(job, n, kCorrected), kCorrected));
  }
  for (const auto& seq : ctx.sequences)
    if (!seq->has_ground_truth())
      inputs.add(seq->name() + "/applied", identity_or_none(stage_file(job, seq->name(), kApplied), kApplied));
  inputs.add("cv", identity_or_none(cv_store_path(job), "cv"));
  return inputs;
}

/// The scores of the odometry and, where every sequence has one, of its correction.
struct ReportData {
  eval::Run odo{"odometry", {}, {}}, cor{"corrected", {}, {}};
  bool corrected = false;
  std::vector<std::size_t> frames;
  double extract_s = 0, odometry_s = 0, total_frames = 0;
  std::string fills;  // measured ground truth only: a simulator's is exact wherever its path came from
  std::string calibrated, gp_corrected;  // the sequences each kind of correction was applied to
  std::string applied;                   // the sequences without ground truth `apply` corrected, and by what
  std::vector<std::string> lost;         // a line for each sequence whose odometry is likely lost
};

// What `apply` gave each sequence without ground truth (its file's source: gp or calibration).
std::string applied_sources(const StageContext& ctx) {
  std::string out;
  for (const auto& seq : ctx.sequences) {
    if (seq->has_ground_truth()) continue;
    const fs::path file = stage_file(ctx.job, seq->name(), kApplied);
    if (!fs::exists(file)) continue;
    const io::H5Store store(file, io::H5Store::Mode::kRead);
    if (!store.is_complete(kApplied, ctx.job.hash("cv"))) continue;
    const std::string source =
        store.has_attribute(kApplied, "source") ? store.string_attribute(kApplied, "source") : "gp";
    out += fmt::format("{}{}: {}", out.empty() ? "" : ", ", seq->name(),
                       source == "calibration" ? "the calibration of every training drive" : "the trained model");
  }
  return out;
}

// Names the stretches where a measured ground truth repeats one motion, and warns about them.
void note_fills(const std::string& name, const geometry::Trajectory& gt_cam, std::string& fills) {
  for (const auto& r : eval::find_repeated_motion(gt_cam)) {
    spdlog::warn(
        "report: the ground truth of sequence {} repeats one motion over frames {}..{} (a "
        "constant-velocity fill, not a measurement); errors there are errors against the fill",
        name, r.first_frame, r.last_frame);
    fills += fmt::format("{}{}: frames {}..{}", fills.empty() ? "" : "; ", name, r.first_frame, r.last_frame);
  }
}

// Scores every sequence with ground truth; writes its ground truth poses and trajectory plot.
ReportData gather(const StageContext& ctx) {
  const Job& job = ctx.job;
  ReportData d;
  for (const auto& seq : ctx.with_ground_truth()) {
    io::H5Store store(job.store_path(seq->name()), io::H5Store::Mode::kRead);
    if (!store.is_complete(kOdometry, job.hash("odometry", seq->name()))) {
      throw InputError("report: sequence " + seq->name() + " has no complete odometry in " + store.path().string());
    }
    const auto gt_cam = io::velodyne_to_camera(seq->ground_truth_velodyne(), seq->Tr());
    if (job.dataset.kind == DatasetSpec::Kind::kKitti) note_fills(seq->name(), gt_cam, d.fills);
    // The ground truth beside the results, so `debias evaluate` can rescore them alone.
    write_trajectory_files(job.output / "poses" / "ground_truth", *seq, seq->ground_truth_velodyne());
    const auto odom_cam = io::velodyne_to_camera(store.read_poses(kOdometry + "/poses"), seq->Tr());
    d.odo.sequences.push_back(eval::evaluate_sequence(seq->name(), gt_cam, odom_cam));
    std::vector<eval::LabelledTrajectory> traj = {{"ground truth", gt_cam}, {"odometry", odom_cam}};
    if (store.is_complete(kCorrected, job.hash("correct"))) {
      const auto cor_cam = io::velodyne_to_camera(store.read_poses(kCorrected + "/poses"), seq->Tr());
      d.cor.sequences.push_back(eval::evaluate_sequence(seq->name(), gt_cam, cor_cam));
      traj.push_back({"corrected", cor_cam});
      const bool calibrated =
          store.has_attribute(kCorrected, "source") && store.string_attribute(kCorrected, "source") == "calibration";
      std::string& list = calibrated ? d.calibrated : d.gp_corrected;
      list += (list.empty() ? "" : ", ") + seq->name();
    }
    eval::write_trajectory_svg(job.output / "plots" / ("trajectory_" + seq->name() + ".svg"), traj,
                               "sequence " + seq->name());
    d.extract_s += store.read_matrix(kExtract + "/stats").col(5).sum();
    d.odometry_s += store.double_attribute(kOdometry, "seconds");
    const Eigen::VectorXd inliers = store.read_matrix(kOdometry + "/stats").col(3);
    const std::string lost = odometry::lost_drive_warning(
        seq->name(), odometry::median_inlier_fraction(std::vector<double>(inliers.begin(), inliers.end())));
    if (!lost.empty()) {
      spdlog::warn("report: {}", lost);
      d.lost.push_back(lost);
    }
    d.total_frames += static_cast<double>(seq->size());
    d.frames.push_back(seq->size());
  }
  if (d.odo.sequences.empty()) throw InputError("report: the job has no sequence with ground truth");
  d.applied = applied_sources(ctx);
  d.corrected = d.cor.sequences.size() == d.odo.sequences.size();
  d.odo.totals = eval::pool(d.odo.sequences);
  if (d.corrected) d.cor.totals = eval::pool(d.cor.sequences);
  return d;
}

// The settings a reader needs to know what was corrected and how.
void write_settings(std::ostream& md, const Job& job) {
  md << "Dataset: "
     << (job.dataset.kind == DatasetSpec::Kind::kSim ? "simulated"
         : job.dataset.kind == DatasetSpec::Kind::kKitti
             ? "KITTI " + job.dataset.root.string()
             : to_string(job.dataset.kind) + " " + job.dataset.root.string())
     << "; kappa = " << job.kappa << "; KITTI vertical-angle correction: "
     << (job.dataset.vertical_angle_correction_deg != 0.0
             ? fmt::format("on ({} deg)", job.dataset.vertical_angle_correction_deg)
             : "off")
     << "; corrected DOF:";
  for (Dof d : job.cv.dofs) md << " " << to_string(d) << " (" << job.cv.features.at(d) << ")";
  md << "; GP " << gp::to_string(job.cv.gp.method) << "; model selection: "
     << (job.cv.select_by_inner_cv
             ? fmt::format("joint inner CV on the training sequences (paired t > {}, no inner sequence worse by more "
                           "than {} %, {} % predictive bound for a new one; at least {} training sequences; beyond "
                           "the paper)",
                           job.cv.selection_min_t, 100.0 * job.cv.selection_max_harm,
                           100.0 * job.cv.selection_harm_level, job.cv.selection_min_sequences)
             : std::string("off (the paper's setting)"))
     << "; variance gate: "
     << (job.cv.variance_gate > 0 ? fmt::format("{} (beyond the paper)", job.cv.variance_gate)
                                  : std::string("off (the paper's setting)"))
     << "; inputs: "
     << (job.cv.inputs == InputWindow::kKappa ? "averaged over the kappa window (beyond the paper)"
                                              : "frame tau's (the paper's)")
     << (job.cv.input_smoothing > 1
             ? fmt::format(", each first smoothed over {} frames centred on it (beyond the paper)",
                           job.cv.input_smoothing)
             : std::string())
     << (job.cv.slow_inputs > 1
             ? fmt::format(", followed by their average over {} frames centred on the window (beyond the paper)",
                           job.cv.slow_inputs)
             : std::string())
     << "; training errors: "
     << (job.cv.target_clip > 0 ? fmt::format("clipped at median +- {} MAD (beyond the paper)", job.cv.target_clip)
                                : std::string("not clipped (the paper's setting)"))
     << ".\n\n";
}

// The paper's Table I: per sequence, then the totals and their relative change.
void write_table(std::ostream& md, const ReportData& d) {
  md << "| Sequence | Frames | Uncorrected t (%) | Corrected t (%) | Uncorrected r (deg/100m) | Corrected r (deg/100m) "
        "| "
        "RPE t (cm) | RPE t corr. (cm) |\n|---|---|---|---|---|---|---|---|\n";
  int improved = 0;
  for (std::size_t i = 0; i < d.odo.sequences.size(); ++i) {
    const auto& a = d.odo.sequences[i].metrics;
    md << "| " << d.odo.sequences[i].name << " | " << d.frames[i] << " | " << fixed4(a.t_err_pct) << " | ";
    if (d.corrected) {
      const auto& b = d.cor.sequences[i].metrics;
      md << fixed4(b.t_err_pct) << " | " << fixed4(a.r_err_deg_per_100m) << " | " << fixed4(b.r_err_deg_per_100m)
         << " | " << fixed4(a.rpe_t_cm) << " | " << fixed4(b.rpe_t_cm) << " |\n";
      // A sequence left uncorrected differs only by rounding: that is not an improvement.
      improved += (b.t_err_pct < a.t_err_pct * (1.0 - 1e-6)) ? 1 : 0;
    } else {
      md << "- | " << fixed4(a.r_err_deg_per_100m) << " | - | " << fixed4(a.rpe_t_cm) << " | - |\n";
    }
  }
  const auto& ta = d.odo.totals.pooled;
  md << "| **Total (all segments)** | " << static_cast<std::size_t>(d.total_frames) << " | " << fixed4(ta.t_err_pct)
     << " | ";
  if (!d.corrected) {
    md << "- | " << fixed4(ta.r_err_deg_per_100m) << " | - | " << fixed4(ta.rpe_t_cm) << " | - |\n\n";
    return;
  }
  const auto& tb = d.cor.totals.pooled;
  const auto& ma = d.odo.totals.mean_of_sequences;
  const auto& mb = d.cor.totals.mean_of_sequences;
  md << fixed4(tb.t_err_pct) << " | " << fixed4(ta.r_err_deg_per_100m) << " | " << fixed4(tb.r_err_deg_per_100m)
     << " | " << fixed4(ta.rpe_t_cm) << " | " << fixed4(tb.rpe_t_cm) << " |\n";
  md << "| Mean of sequences | | " << fixed4(ma.t_err_pct) << " | " << fixed4(mb.t_err_pct) << " | "
     << fixed4(ma.r_err_deg_per_100m) << " | " << fixed4(mb.r_err_deg_per_100m) << " | | |\n\n";
  if (std::isfinite(ta.t_err_pct)) {
    md << fmt::format(
        "Relative change of the total translational error: {:+.2f} % ({} of {} sequences improved). "
        "Rotational: {:+.2f} %.\n\n",
        relative_change(ta.t_err_pct, tb.t_err_pct), improved, d.odo.sequences.size(),
        relative_change(ta.r_err_deg_per_100m, tb.r_err_deg_per_100m));
  } else {
    // Too short for the devkit: say so, and what the one-frame error did instead.
    md << fmt::format(
        "No sequence is long enough for a 100 m segment, so there is no KITTI drift to compare; the one-frame "
        "RPE changes by {:+.2f} %.\n\n",
        relative_change(ta.rpe_t_cm, tb.rpe_t_cm));
  }
}

// Per-DOF hyperparameters of the cross-validation folds.
void write_hyperparameters(std::ostream& md, const Job& job, const ReportData& d, const io::H5Store& cv) {
  md << "## GP hyperparameters per fold\n\n"
        "`applied`: what the correction used after model selection on the training sequences (gp, constant = "
        "their mean error, none), with the paired t of the GP's inner-CV drift improvement.\n\n"
        "| Fold | DOF | feature | applied | t (gp) | sigma_f | sigma_n | length scales | n | fit (s) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : d.odo.sequences) {
    for (Dof dof : job.cv.dofs) {
      const std::string g = "cv/" + s.name + "/" + to_string(dof);
      if (!cv.exists(g)) continue;
      std::string ls;
      for (double v : cv.read_vector(g + "/length_scales")) ls += fmt::format("{:.3g} ", v);
      const bool selected = cv.has_attribute(g, "correction");
      md << fmt::format("| {} | {} | {} | {} | {} | {:.3e} | {:.3e} | {}| {} | {:.1f} |\n", s.name, to_string(dof),
                        cv.string_attribute(g, "feature"), selected ? cv.string_attribute(g, "correction") : "gp",
                        selected ? fmt::format("{:.2f}", cv.double_attribute(g, "inner_t_gp")) : "",
                        cv.double_attribute(g, "sigma_f"), cv.double_attribute(g, "sigma_n"), ls,
                        cv.int_attribute(g, "n_train"), cv.double_attribute(g, "seconds"));
    }
  }
  md << "\n";
}

// Where the time went; the cv row only when a complete cv ran.
void write_time(std::ostream& md, const ReportData& d, std::optional<double> cv_seconds) {
  md << fmt::format(
      "## Time\n\n| Stage | seconds | frames/s |\n|---|---|---|\n| extract (CPU, summed over frames) | {:.1f} | "
      "{:.1f} |\n"
      "| odometry (wall, per sequence summed) | {:.1f} | {:.1f} |\n",
      d.extract_s, d.extract_s > 0 ? d.total_frames / d.extract_s : 0.0, d.odometry_s,
      d.odometry_s > 0 ? d.total_frames / d.odometry_s : 0.0);
  if (cv_seconds) md << fmt::format("| cv (wall) | {:.1f} | |\n", *cv_seconds);
  md << "\n";
}

// The report's settings are the correction's (cv's); its code revision (StageInfo) is added so
// that a report written by older code is written again.
std::string report_settings(const Job& job) {
  const int revision = stage_info("report").revision;
  return revision > 0 ? job.hash("cv") + "|revision=" + std::to_string(revision) : job.hash("cv");
}

}  // namespace

bool report_is_current(const StageContext& ctx) {
  return record_is_current(ctx.job, "report", report_settings(ctx.job), report_inputs(ctx),
                           ctx.job.output / "report.md");
}

void run_report(const StageContext& ctx) {
  const Job& job = ctx.job;
  const Inputs inputs = report_inputs(ctx);
  if (!ctx.options.force && record_is_current(job, "report", report_settings(job), inputs, job.output / "report.md")) {
    spdlog::info("report: complete for this job, skipped");
    return;
  }
  const ReportData d = gather(ctx);
  std::vector<eval::Run> runs = {d.odo};
  std::vector<eval::LabelledLengthErrors> lengths = {{"odometry", d.odo.totals.per_length}};
  if (d.corrected) {
    runs.push_back(d.cor);
    lengths.push_back({"corrected", d.cor.totals.per_length});
  }
  eval::write_segment_error_svg(job.output / "plots" / "segment_errors.svg", lengths,
                                job.name + ": error against segment length");

  eval::ReportMeta meta;
  meta.title = "debias report: " + job.name;
  meta.notes.push_back({"kappa", std::to_string(job.kappa)});
  meta.notes.push_back({"vertical_angle_correction_deg", fmt::format("{}", job.dataset.vertical_angle_correction_deg)});
  meta.notes.push_back({"dataset", to_string(job.dataset.kind)});
  if (!d.fills.empty()) meta.notes.push_back({"ground_truth_fills", d.fills});
  if (!d.applied.empty()) meta.notes.push_back({"applied", d.applied});
  if (!d.lost.empty()) meta.notes.push_back({"odometry_lost", fmt::format("{}", fmt::join(d.lost, "; "))});
  eval::write_runs_json(job.output / "report.json", runs, meta);

  // report.md: the paper's Table I, then what a reader needs to trust it.
  std::ostringstream md;
  md << "# " << meta.title << "\n\n";
  write_settings(md, job);
  md << "Corrected trajectories are leave-one-sequence-out: each sequence is corrected by GPs fitted on the "
        "others. Where the error lives and what the features explain: `diagnosis.md`.\n\n";
  write_table(md, d);
  for (const auto& line : d.lost) md << "**Warning:** " << line << ".\n\n";
  if (d.corrected && job.calibrate.enabled) {
    md << "Corrected by the odometry rerun with the other drives' per-laser calibration (calibrate stage, beyond "
          "the paper): "
       << (d.calibrated.empty() ? "none" : d.calibrated)
       << "; by Algorithm 1 with the cross-validated correction: " << (d.gp_corrected.empty() ? "none" : d.gp_corrected)
       << ".\n\n";
  }
  if (!d.applied.empty())
    md << "Sequences without ground truth (`apply`, `poses/applied/`), corrected by " << d.applied << ".\n\n";
  md << "Totals are the devkit's: the mean over all segments of all sequences (segment-weighted). "
        "Sequences shorter than 100 m have no segments (n/a); the one-frame RPE still scores them.\n\n";
  if (!d.fills.empty()) {
    md << "Ground truth check: the ground truth repeats one frame-to-frame motion (to 0.02 deg and 5 mm, while "
          "moving) over "
       << d.fills
       << ". That is a constant-velocity fill, not a measurement (measured ground truth changes its motion by "
          "~0.1 deg a frame); errors in those frames are errors against the fill.\n\n";
  }
  std::optional<double> cv_seconds;
  if (fs::exists(cv_store_path(job))) {
    const io::H5Store cv(cv_store_path(job), io::H5Store::Mode::kRead);
    if (cv.is_complete("cv", job.hash("cv"))) {
      write_hyperparameters(md, job, d, cv);
      cv_seconds = cv.double_attribute("cv", "seconds");
    }
  }
  write_time(md, d, cv_seconds);
  md << "Plots: `plots/segment_errors.svg`, `plots/trajectory_<seq>.svg`. Trajectories (KITTI format, camera frame): "
        "`poses/odometry/`, `poses/corrected/`.\n";
  base::write_file_atomically(job.output / "report.md", md.str());
  write_record(job, "report", report_settings(job), inputs);
  spdlog::info("report: {} (total t_err {} % -> {} %)", (job.output / "report.md").string(),
               fixed4(d.odo.totals.pooled.t_err_pct), d.corrected ? fixed4(d.cor.totals.pooled.t_err_pct) : "n/a");
}

}  // namespace debias::pipeline
