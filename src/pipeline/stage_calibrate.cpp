// calibrate: the sensor's per-laser errors learned on the training drives at their ground truth,
// and each held-out drive's odometry run again with them (beyond the paper).
//
// Why: the bias the correction learns is mostly the sensor's (the per-laser calibration error
// moves the simulated HDL-64E's odometry most, results/odometry/bias-sources.md), and the sensor
// is the same on every drive while the world is not. A trajectory correction must learn how that
// error turns into drift in each world, from five to eleven drives (results/suite/input-probe.md:
// it cannot); the calibration itself is one set of numbers per laser, observed on every drive.
// The odometry's own self-calibration cannot separate a laser's errors from the pose on open
// roads (results/odometry/self-calibration.md); at a known pose nothing absorbs them.
//
// Per sequence with ground truth, store/<seq>/lasers.h5: the drive placed at its true poses,
// each frame's planar keypoints matched against the map of the earlier frames, every match's
// residual added to its laser's 2x2 normal equations (LaserCalibration). Equations add over
// drives, so a set of training drives' calibration is the solve of their sum.
// Per held-out sequence s, store/<s>/calibrated.h5: s's odometry with the calibration of the
// other drives, and the evidence whether it may be applied, from the training drives alone: each
// training drive t is run again with the calibration of the drives other than s and t, and its
// drift against its plain odometry's is stored. The correct stage tests it (decide_calibration:
// no drive's drift may grow by more than calibrate.max_harm, the mean relative gain needs a paired
// t of calibrate.min_t) and applies the calibrated odometry where the test accepts it and its
// inner gain is larger than the GP correction's.
// Per drive without ground truth, store/<t>/calibrated.h5: its odometry with every training
// drive's calibration; `apply` decides the same way, the folds' outer runs its evidence.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "debias/base/error.hpp"
#include "debias/base/median.hpp"
#include "debias/correction/correction.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/store.hpp"
#include "debias/odometry/lidar_odometry.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
#include "debias/pipeline/stop.hpp"
#include "stage_calibrate.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"
#include "training_data.hpp"

namespace debias::pipeline {
namespace {

using odometry::LaserCalibration;
using odometry::LaserError;
using Equations = std::vector<LaserCalibration::Equations>;

// The drive at its true poses: its lasers' equations (written for the uncorrected points). The
// map the keypoints are matched against carries the same errors; each pass after the first
// corrects keypoints and map with the drive's own estimate from the pass before, so the equations
// are not attenuated by the map's error (the drive's data alone: no other drive enters them).
Equations equations_at_truth(const Job& job, const SequenceSource& seq) {
  const io::H5Store store(stage_file(job, seq.name(), kExtract), io::H5Store::Mode::kRead);
  const auto& truth = seq.ground_truth_velodyne();
  std::vector<LaserError> estimate;
  Equations eq;
  const odometry::LidarOdometry::AtPose how{
      .gate = job.calibrate.gate, .min_range = job.calibrate.min_range, .plane_radius = job.calibrate.plane_radius};
  for (int pass = 0; pass < job.calibrate.passes; ++pass) {
    odometry::LidarOdometry odom(job.odometry);
    odom.set_laser_errors(estimate);
    for (std::size_t f = 0; f < seq.size(); ++f) {
      stop_point("calibrate " + seq.name() + " frame " + std::to_string(f));
      odom.observe_at_pose(read_keypoints(store, f), truth[f], how);
    }
    eq = odom.laser_calibration().equations();
    LaserCalibration own(job.odometry);
    own.add_equations(eq);
    own.update();
    estimate = own.errors();
  }
  return eq;
}

void write_equations(const Job& job, const SequenceSource& seq, const Inputs& inputs, const std::string& hash,
                     const Equations& eq) {
  io::RowMatrixXd m(static_cast<Eigen::Index>(eq.size()), 5);
  for (std::size_t l = 0; l < eq.size(); ++l)
    m.row(static_cast<Eigen::Index>(l)) << eq[l].A(0, 0), eq[l].A(0, 1), eq[l].A(1, 1), eq[l].b(0), eq[l].b(1);
  io::H5Store out = begin_stage_file(stage_file(job, seq.name(), kLasers), kLasers, "calibrate", hash, inputs);
  out.write(kLasers + "/equations", m,
            {"m^2|m|1|m^2|m", "sensor",
             "per laser (ring from the bottom): the normal equations A00 A01 A11 b0 b1 of its (elevation, range) "
             "error from the drive's planar keypoints at their ground-truth poses (LaserCalibration)"});
  publish_stage_file(out, kLasers, job, seq.name());
}

Equations read_equations(const Job& job, const std::string& seq) {
  const io::H5Store in(stage_file(job, seq, kLasers), io::H5Store::Mode::kRead);
  const io::RowMatrixXd m = in.read_matrix(kLasers + "/equations");
  Equations eq(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index l = 0; l < m.rows(); ++l) {
    auto& e = eq[static_cast<std::size_t>(l)];
    e.A << m(l, 0), m(l, 1), m(l, 1), m(l, 2);
    e.b << m(l, 3), m(l, 4);
  }
  return eq;
}

// The calibration the drives `from` teach (their equations summed in job order).
std::vector<LaserError> solve(const Job& job, const std::vector<const Equations*>& from) {
  LaserCalibration sum(job.odometry);
  for (const Equations* eq : from) sum.add_equations(*eq);
  sum.update();
  return sum.errors();
}

// The odometry of `seq` with its keypoints corrected by `errors`.
geometry::Trajectory odometry_with(const Job& job, const SequenceSource& seq, const std::vector<LaserError>& errors) {
  const io::H5Store store(stage_file(job, seq.name(), kExtract), io::H5Store::Mode::kRead);
  odometry::LidarOdometry odom(job.odometry);
  odom.set_laser_errors(errors);
  for (std::size_t f = 0; f < seq.size(); ++f) {
    stop_point("calibrate " + seq.name() + " odometry frame " + std::to_string(f));
    odom.register_frame(read_keypoints(store, f), seq.times()[f]);
  }
  return odom.poses();
}

}  // namespace

double drive_drift(const SequenceSource& seq, const geometry::Trajectory& poses) {
  return eval::evaluate_sequence(seq.name(), io::velodyne_to_camera(seq.ground_truth_velodyne(), seq.Tr()),
                                 io::velodyne_to_camera(poses, seq.Tr()))
      .metrics.t_err_pct;
}

namespace {

// One odometry run of the stage: `drive` with the calibration of the training drives not in
// `without` (a fold's nested run leaves out the held-out drive and itself, its outer run the
// held-out drive; a drive without ground truth takes every training drive's).
struct Run {
  const SequenceSource* drive = nullptr;
  std::vector<std::size_t> without;  // indices into the training sequences
  bool nested = false;               // its drift is evidence of a fold's test
  std::vector<LaserError> errors;
  double drift = NAN;
  geometry::Trajectory poses;
};

}  // namespace

CalibrationDecision decide_calibration(const std::vector<double>& plain, const std::vector<double>& calibrated,
                                       const CalibrateStage& c) {
  CalibrationDecision d;
  std::vector<double> gains;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    if (!(plain[i] > 0) || !std::isfinite(calibrated[i])) continue;
    gains.push_back(1.0 - calibrated[i] / plain[i]);
  }
  if (static_cast<int>(gains.size()) + 1 < c.min_sequences) {
    d.reason = fmt::format("{} training drives with a 100 m segment, {} needed", gains.size(), c.min_sequences - 1);
    return d;
  }
  const double n = static_cast<double>(gains.size());
  d.mean_gain = std::accumulate(gains.begin(), gains.end(), 0.0) / n;
  double ss = 0;
  for (double g : gains) ss += (g - d.mean_gain) * (g - d.mean_gain);
  const double sd = std::sqrt(ss / (n - 1.0));
  d.t = sd > 0 ? d.mean_gain / (sd / std::sqrt(n)) : (d.mean_gain > 0 ? INFINITY : 0.0);
  d.worst = -*std::min_element(gains.begin(), gains.end());
  // The held-out drive is one more draw from the population the training drives sample: its
  // relative change is predicted as -mean + q sd sqrt(1 + 1/n), q the Student-t quantile at
  // harm_level (as the cv stage's selection bounds a new sequence's change).
  const double q = boost::math::quantile(boost::math::students_t(n - 1.0), c.harm_level);
  d.bound = -d.mean_gain + q * sd * std::sqrt(1.0 + 1.0 / n);
  if (d.worst > c.max_harm) {
    d.reason = fmt::format("a training drive's drift grew by {:.1f} % with it (at most {:.1f} %)", 100 * d.worst,
                           100 * c.max_harm);
  } else if (d.t < c.min_t) {
    d.reason = fmt::format("the training drives' mean gain {:.1f} % has t {:.2f} (at least {:.2f})", 100 * d.mean_gain,
                           d.t, c.min_t);
  } else if (d.bound > c.max_harm) {
    d.reason = fmt::format(
        "the training drives' changes (mean gain {:.1f} %, t {:.2f}) bound a new drive's at "
        "{:+.1f} % ({:.0f} % predictive), above {:.1f} %",
        100 * d.mean_gain, d.t, 100 * d.bound, 100 * c.harm_level, 100 * c.max_harm);
  } else {
    d.accepted = true;
    d.reason = fmt::format("the training drives' drift fell by {:.1f} % on average (t {:.2f}, worst {:+.1f} %)",
                           100 * d.mean_gain, d.t, 100 * d.worst);
  }
  return d;
}

CalibrationDecision refine_decision(const CalibrationDecision& base, CalibrationDecision refined,
                                    const CalibrateStage& c) {
  if (refined.accepted && !(base.mean_gain > 0 && base.t >= c.min_t)) {
    refined.accepted = false;
    refined.reason +=
        fmt::format(", but the calibration it refines does not help them on average (mean gain {:.1f} %, t {:.2f})",
                    100 * base.mean_gain, base.t);
  }
  return refined;
}

ErrorSum error_sum(const geometry::Trajectory& truth, const geometry::Trajectory& poses, int kappa) {
  ErrorSum s;
  for (const geometry::Vec6& xi : correction::kappa_window_errors(truth, poses, kappa)) s.xi += xi;
  s.length = window_lengths(poses, kappa).sum();
  return s;
}

double mean_climb(const geometry::Trajectory& odometry, int kappa) {
  double climb = 0.0;
  int windows = 0;
  for (std::size_t b = static_cast<std::size_t>(kappa); b < odometry.size(); ++b) {
    const geometry::Mat4& from = odometry[b - static_cast<std::size_t>(kappa)];
    const double length = (odometry[b].topRightCorner<3, 1>() - from.topRightCorner<3, 1>()).norm();
    if (length < 1.0) continue;  // a stop climbs nothing per metre
    climb += std::abs(odometry[b](2, 3) - from(2, 3)) / length;
    ++windows;
  }
  return windows > 0 ? climb / windows : 0.0;
}

std::vector<std::size_t> drives_climbing_alike(const std::vector<double>& climbs, double climb, double ratio,
                                               std::optional<std::size_t> skip) {
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < climbs.size(); ++j)
    if (j != skip && (ratio <= 0 || (climbs[j] <= ratio * climb && climb <= ratio * climbs[j]))) out.push_back(j);
  return out;
}

geometry::Vec6 pooled_error_rate(const std::vector<ErrorSum>& drives, bool shrink) {
  ErrorSum total;
  std::vector<geometry::Vec6> rates;
  for (const ErrorSum& d : drives) {
    total.xi += d.xi;
    total.length += d.length;
    if (d.length > 0) rates.push_back(d.xi / d.length);
  }
  if (!shrink) return total.length > 0 ? geometry::Vec6(total.xi / total.length) : geometry::Vec6::Zero();
  if (rates.size() < 2) return geometry::Vec6::Zero();
  const double n = static_cast<double>(rates.size());
  geometry::Vec6 shrunk;
  for (int k = 0; k < 6; ++k) {
    std::vector<double> v;
    for (const geometry::Vec6& r : rates) v.push_back(r(k));
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
    double spread = 0.0;
    for (double x : v) spread += (x - mean) * (x - mean) / (n - 1.0);
    const double centre = base::median(v);
    const double m2 = centre * centre, s2 = spread * (1.0 + 1.0 / n);
    shrunk(k) = m2 + s2 > 0 ? centre * m2 / (m2 + s2) : 0.0;
  }
  return shrunk;
}

geometry::Trajectory with_error_rate(const geometry::Trajectory& poses, const geometry::Vec6& rate,
                                     const std::vector<correction::Dof>& dofs, int kappa) {
  const Eigen::VectorXd length = window_lengths(poses, kappa);
  std::vector<geometry::Vec6> xi(static_cast<std::size_t>(length.size()));
  for (Eigen::Index i = 0; i < length.size(); ++i) xi[static_cast<std::size_t>(i)] = rate * length(i);
  return correction::apply_correction(poses, correction::select_dofs(xi, dofs), kappa);
}

namespace {

// What every fold's file depends on: each training drive's equations and odometry.
Inputs fold_inputs(const Job& job, const std::vector<std::shared_ptr<SequenceSource>>& train) {
  Inputs inputs;
  inputs.add("layout", "inner poses");  // files from before the nested runs' trajectories were kept are stale
  for (const auto& s : train) {
    inputs.add_file(s->name() + "/lasers", stage_file(job, s->name(), kLasers), kLasers,
                    "run `debias calibrate` first");
    inputs.add_file(s->name() + "/odometry", stage_file(job, s->name(), kOdometry), kOdometry,
                    "run `debias odometry` first");
  }
  return inputs;
}

void write_laser_errors(io::H5Store& out, const std::vector<LaserError>& errors, const std::string& from) {
  io::RowMatrixXd m(static_cast<Eigen::Index>(errors.size()), 2);
  for (std::size_t l = 0; l < errors.size(); ++l)
    m.row(static_cast<Eigen::Index>(l)) << errors[l].elevation, errors[l].range;
  out.write(kCalibrated + "/laser_errors", m,
            {"rad|m", "sensor", "per laser (ring from the bottom): elevation error, range error, " + from});
}

// Fold `s` of the training sequences: its calibrated odometry and the nested runs' evidence (the
// correct stage decides from it, so the test's settings do not cost these runs again).
void write_fold(const Job& job, const SequenceSource& seq, const Inputs& inputs, const Run& outer,
                const std::vector<std::string>& names, const std::vector<double>& plain,
                const std::vector<double>& calibrated, const std::vector<const geometry::Trajectory*>& inner_poses) {
  const std::vector<LaserError>& errors = outer.errors;
  io::H5Store out = begin_stage_file(stage_file(job, seq.name(), kCalibrated), kCalibrated, "calibrate",
                                     job.hash("calibrate"), inputs);
  out.write(kCalibrated + "/poses", outer.poses,
            {"m", "world<-velodyne", "T_w_s of the odometry with the other drives' per-laser calibration"});
  write_laser_errors(out, errors, "from the other drives");
  io::RowMatrixXd inner(static_cast<Eigen::Index>(plain.size()), 2);
  for (std::size_t i = 0; i < plain.size(); ++i) inner.row(static_cast<Eigen::Index>(i)) << plain[i], calibrated[i];
  out.write(kCalibrated + "/inner_drift", inner,
            {"%|%", "none",
             "per training drive (attribute inner_sequences): t_err of its odometry, and with the calibration of "
             "the drives other than it and the held-out one"});
  std::string list;
  for (const auto& nm : names) list += (list.empty() ? "" : " ") + nm;
  out.set_attribute(kCalibrated, "inner_sequences", list);
  // The nested runs' trajectories: what a correction of the calibrated odometry learns from
  // (the correct stage's per-metre constant), the held-out drive's calibration never in them.
  for (std::size_t i = 0; i < names.size(); ++i)
    out.write(kCalibrated + "/inner/" + names[i] + "/poses", *inner_poses[i],
              {"m", "world<-velodyne",
               "T_w_s of this training drive's odometry with the calibration of the drives other than it and the "
               "held-out one"});
  publish_stage_file(out, kCalibrated, job, seq.name());
  const CalibrationDecision d = decide_calibration(plain, calibrated, job.calibrate);
  spdlog::info("calibrate {}: {} (the correct stage decides)", seq.name(), d.reason);
}

// A drive without ground truth (corrected by `apply`): its odometry with the calibration of every
// training drive. apply decides from the folds' outer runs whether to use it.
void write_test_drive(const Job& job, const SequenceSource& seq, const Inputs& inputs, const Run& run,
                      const std::vector<std::shared_ptr<SequenceSource>>& train) {
  io::H5Store out = begin_stage_file(stage_file(job, seq.name(), kCalibrated), kCalibrated, "calibrate",
                                     job.hash("calibrate"), inputs);
  out.write(kCalibrated + "/poses", run.poses,
            {"m", "world<-velodyne", "T_w_s of the odometry with every training drive's per-laser calibration"});
  write_laser_errors(out, run.errors, "from every training drive");
  std::string list;
  for (const auto& s : train) list += (list.empty() ? "" : " ") + s->name();
  out.set_attribute(kCalibrated, "training_sequences", list);
  publish_stage_file(out, kCalibrated, job, seq.name());
  spdlog::info("calibrate {}: odometry with the calibration of {} training drives (apply decides)", seq.name(),
               train.size());
}

// What a drive without ground truth's file depends on: what every fold does (`fold`,
// fold_inputs) and its own scans.
Inputs test_inputs(Inputs fold, const Job& job, const SequenceSource& seq) {
  fold.add_file("extract", stage_file(job, seq.name(), kExtract), kExtract, "run `debias extract` first");
  return fold;
}

// The drives without ground truth that calibrate writes a file for (the one --fold names).
std::vector<const SequenceSource*> test_drives(const StageContext& ctx) {
  std::vector<const SequenceSource*> out;
  for (const auto& s : ctx.sequences)
    if (!s->has_ground_truth() && (!ctx.options.fold || *ctx.options.fold == s->name())) out.push_back(s.get());
  return out;
}

// Every fold not yet current (one outer run and a nested run per other training drive) and every
// drive without ground truth not yet current, all runs in parallel (each run's frames in order),
// then each file.
void run_folds(const StageContext& ctx, const std::vector<std::shared_ptr<SequenceSource>>& train,
               const std::vector<Equations>& eq, const Inputs& inputs) {
  const Job& job = ctx.job;
  const std::size_t n = train.size();
  const std::string key = stage_key(job.hash("calibrate"), inputs);
  std::vector<std::size_t> folds;
  for (std::size_t s = 0; s < n; ++s) {
    if (ctx.options.fold && *ctx.options.fold != train[s]->name()) continue;
    if (ctx.options.force || !is_current(stage_file(job, train[s]->name(), kCalibrated), kCalibrated, key))
      folds.push_back(s);
  }
  std::vector<const SequenceSource*> tests;
  std::vector<Inputs> tests_inputs;
  for (const SequenceSource* t : test_drives(ctx)) {
    Inputs t_inputs = test_inputs(inputs, job, *t);
    if (ctx.options.force ||
        !is_current(stage_file(job, t->name(), kCalibrated), kCalibrated, stage_key(job.hash("calibrate"), t_inputs))) {
      tests.push_back(t);
      tests_inputs.push_back(std::move(t_inputs));
    }
  }
  if (folds.empty() && tests.empty()) {
    spdlog::info("calibrate: every fold complete for this job, skipped");
    return;
  }
  std::vector<Run> runs;
  for (std::size_t s : folds)
    for (std::size_t t = 0; t < n; ++t)  // t == s: the outer run
      runs.push_back(
          {train[t].get(), t == s ? std::vector<std::size_t>{s} : std::vector<std::size_t>{s, t}, t != s, {}, NAN, {}});
  for (const SequenceSource* t : tests) runs.push_back({t, {}, false, {}, NAN, {}});
  Progress progress("calibrate", runs.size(), "odometry runs");
  tbb::parallel_for(std::size_t{0}, runs.size(), [&](std::size_t r) {
    Run& run = runs[r];
    std::vector<const Equations*> from;
    for (std::size_t u = 0; u < n; ++u)
      if (std::find(run.without.begin(), run.without.end(), u) == run.without.end()) from.push_back(&eq[u]);
    run.errors = solve(job, from);
    run.poses = odometry_with(job, *run.drive, run.errors);
    if (run.nested) run.drift = drive_drift(*run.drive, run.poses);
    progress.advance();
  });
  progress.finish();
  if (!folds.empty()) {
    std::vector<double> plain(n);
    for (std::size_t t = 0; t < n; ++t) plain[t] = drive_drift(*train[t], read_odometry(job, train[t]->name()));
    for (std::size_t k = 0; k < folds.size(); ++k) {
      const std::size_t s = folds[k];
      std::vector<std::string> names;
      std::vector<double> p, c;
      std::vector<const geometry::Trajectory*> inner_poses;
      const Run* outer = nullptr;
      for (std::size_t t = 0; t < n; ++t) {
        const Run& run = runs[k * n + t];
        if (t == s) {
          outer = &run;
          continue;
        }
        names.push_back(train[t]->name());
        p.push_back(plain[t]);
        c.push_back(run.drift);
        inner_poses.push_back(&run.poses);
      }
      write_fold(job, *train[s], inputs, *outer, names, p, c, inner_poses);
    }
  }
  for (std::size_t k = 0; k < tests.size(); ++k)
    write_test_drive(job, *tests[k], tests_inputs[k], runs[folds.size() * n + k], train);
}

// What a drive's equations depend on: its keypoints and its ground truth.
Inputs lasers_inputs(const Job& job, const SequenceSource& seq) {
  Inputs inputs;
  inputs.add_file("extract", stage_file(job, seq.name(), kExtract), kExtract, "run `debias extract` first");
  inputs.add("truth", seq.input_identity());
  return inputs;
}

bool lasers_current(const Job& job, const SequenceSource& seq) {
  try {
    return is_current(stage_file(job, seq.name(), kLasers), kLasers,
                      stage_key(job.hash("calibrate"), lasers_inputs(job, seq)));
  } catch (const InputError&) {
    return false;  // its keypoints are missing
  }
}

// --fold names a sequence of the job, and every training drive's equations are there.
void check_fold(const StageContext& ctx, const std::vector<std::shared_ptr<SequenceSource>>& train) {
  const Job& job = ctx.job;
  std::string names;
  bool known = false;
  for (const auto& s : ctx.sequences) {
    known = known || s->name() == *ctx.options.fold;
    names += (names.empty() ? "" : " ") + s->name();
  }
  if (!known)
    throw InputError("calibrate --fold " + *ctx.options.fold + ": not a sequence of this job (" + names + ")");
  std::string missing;
  for (const auto& s : train)
    if (!lasers_current(job, *s)) missing += (missing.empty() ? "" : " ") + s->name();
  if (!missing.empty())
    throw InputError("calibrate --fold " + *ctx.options.fold + ": no current per-laser equations of " + missing +
                     "; run `debias calibrate --sequence` on each, or `debias calibrate`");
}

}  // namespace

void run_calibrate(const StageContext& ctx) {
  const Job& job = ctx.job;
  if (!job.calibrate.enabled) {
    spdlog::info("calibrate: off (stages.calibrate.enabled: false)");
    return;
  }
  const auto train = ctx.with_ground_truth();
  const std::size_t n = train.size();
  const std::string hash = job.hash("calibrate");
  // Each drive at its truth: its equations (cheap next to an odometry run; no optimisation).
  // With --sequence (a scheduler's sequence unit) only that drive's, with --fold none.
  const std::optional<std::string>& only = ctx.options.sequence;
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    const SequenceSource& seq = *train[i];
    if ((only && *only != seq.name()) || ctx.options.fold) return;
    const Inputs inputs = lasers_inputs(job, seq);
    if (!ctx.options.force && is_current(stage_file(job, seq.name(), kLasers), kLasers, stage_key(hash, inputs))) {
      spdlog::info("calibrate {}: its equations are complete for this job, skipped", seq.name());
      return;
    }
    write_equations(job, seq, inputs, hash, equations_at_truth(job, seq));
  });
  if (only) {
    spdlog::info("calibrate {}: its equations only (--sequence); its fold: `debias calibrate --fold {}`", *only, *only);
    return;
  }
  // A fold (or a drive without ground truth's run) needs every training drive's equations.
  if (ctx.options.fold) check_fold(ctx, train);
  std::vector<Equations> eq(n);
  for (std::size_t i = 0; i < n; ++i) eq[i] = read_equations(job, train[i]->name());
  run_folds(ctx, train, eq, fold_inputs(job, train));
}

std::string calibrate_fold_state(const StageContext& ctx, const SequenceSource& seq) {
  const Job& job = ctx.job;
  if (!job.calibrate.enabled) return "n/a";
  const auto train = ctx.with_ground_truth();
  const fs::path file = stage_file(job, seq.name(), kCalibrated);
  try {
    const Inputs inputs =
        seq.has_ground_truth() ? fold_inputs(job, train) : test_inputs(fold_inputs(job, train), job, seq);
    for (const auto& s : train)
      if (!lasers_current(job, *s)) throw InputError("");
    if (is_current(file, kCalibrated, stage_key(job.hash("calibrate"), inputs))) return "complete";
  } catch (const InputError&) {
  }
  return fs::exists(file) ? "stale" : "missing";
}

bool calibrate_equations_done(const Job& job, const SequenceSource& seq) {
  return !job.calibrate.enabled || !seq.has_ground_truth() || lasers_current(job, seq);
}

std::string calibrate_state(const StageContext& ctx) {
  if (!ctx.job.calibrate.enabled) return "off";
  std::vector<const SequenceSource*> files = test_drives(ctx);  // every file the stage writes
  for (const auto& s : ctx.with_ground_truth()) files.push_back(s.get());
  bool any = false, all = !ctx.with_ground_truth().empty();
  for (const SequenceSource* s : files) {
    const std::string state = calibrate_fold_state(ctx, *s);
    any = any || state != "missing";
    all = all && state == "complete";
  }
  return all ? "complete" : any ? "stale" : "missing";
}

}  // namespace debias::pipeline
