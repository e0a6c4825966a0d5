// correct: Algorithm 1 with the cross-validated predictions; train / apply: one model fitted on
// every sequence with ground truth, applied to sequences without (the paper's KITTI 11..21 flow).
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/correction/correction.hpp"
#include "debias/gp/model_io.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/stages.hpp"
#include "debias/pipeline/stop.hpp"
#include "model_selection.hpp"
#include "stage_calibrate.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"
#include "training_data.hpp"

namespace debias::pipeline {
namespace {

/// Where a corrected trajectory goes: its stage file's group, the stage, the poses/ folder.
struct CorrectedOutput {
  std::string group, stage, folder;
};

void write_corrected(const Job& job, const SequenceSource& seq, const CorrectedOutput& out, const Inputs& inputs,
                     const geometry::Trajectory& corrected, double seconds = -1.0, bool calibrated = false,
                     const std::string& calibration_note = "") {
  const std::string& g = out.group;
  // The correct stage's own settings (calibrate.compare_with_gp) enter its hash beside the cv's.
  const std::string settings = job.hash(out.stage == "correct" ? "correct" : "cv");
  io::H5Store store = begin_stage_file(stage_file(job, seq.name(), g), g, out.stage, settings, inputs);
  store.write(g + "/poses", corrected,
              {"m", "world<-velodyne",
               calibrated ? "T_w_s of the odometry with the other drives' per-laser calibration (calibrate stage)"
                          : "T_w_s after the correction of Algorithm 1"});
  store.set_attribute(g, "source", std::string(calibrated ? "calibration" : "gp"));
  if (!calibration_note.empty()) store.set_attribute(g, "calibration", calibration_note);
  store.set_attribute(g, "kappa", static_cast<std::int64_t>(job.kappa));
  if (seconds >= 0.0) store.set_attribute(g, "seconds", seconds);
  publish_stage_file(store, g, job, seq.name());
  write_trajectory_files(job.output / "poses" / out.folder, seq, corrected);
}

/// The identity of a model file: its stamp, or for a file written elsewhere its size and time.
std::string model_identity(const fs::path& model) {
  const std::string id = identity_or_none(model, "");
  return id != "none" ? id : file_identity(model, model.parent_path());
}

/// The GP correction's mean relative drift gain on the inner held-out drives of the fold holding
/// out `seq` (0 where the cv stage did not score by drift).
double gp_inner_gain(const Job& job, const io::H5Store& cv, const std::string& seq) {
  double gain = 0.0;
  for (Dof d : job.cv.dofs) {
    const std::string g = "cv/" + seq + "/" + to_string(d);
    if (cv.has_attribute(g, "inner_joint_gain") && cv.string_attribute(g, "inner_score") == "mean relative t_err gain")
      gain = std::max(gain, cv.double_attribute(g, "inner_joint_gain"));
  }
  return gain;
}

/// The names in a space-separated list (the calibrate stage's inner_sequences).
std::vector<std::string> split_words(const std::string& list) {
  std::istringstream in(list);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

/// A drive with ground truth as the calibrate candidates' tests need it, read once for every fold.
struct TrainingDrive {
  const SequenceSource* source = nullptr;
  geometry::Trajectory plain;  ///< its odometry
};
using TrainingDrives = std::map<std::string, TrainingDrive>;

/// Runs of the calibrate stage that tell whether its calibration helps a drive it was not learned
/// on: per training drive its plain odometry's drift and its odometry with a calibration learned
/// without it. For a fold of `correct`, its nested runs (the calibration of the drives other than
/// it and the held-out one); for `apply`, the folds' outer runs.
struct EvidenceRuns {
  std::vector<const TrainingDrive*> drives;
  std::vector<double> plain_drift;
  std::vector<geometry::Trajectory> calibrated;
};
EvidenceRuns read_nested_runs(const io::H5Store& store, const TrainingDrives& drives) {
  EvidenceRuns runs;
  const std::vector<std::string> names = split_words(store.string_attribute(kCalibrated, "inner_sequences"));
  const io::RowMatrixXd inner = store.read_matrix(kCalibrated + "/inner_drift");
  if (inner.rows() != static_cast<Eigen::Index>(names.size()))
    throw InputError("correct: " + store.path().string() + " has " + std::to_string(inner.rows()) +
                     " inner_drift rows for " + std::to_string(names.size()) + " inner sequences");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& t = names[i];
    const auto it = drives.find(t);
    if (it == drives.end())
      throw InputError("correct: " + store.path().string() + " names inner drive " + t +
                       ", which has no ground truth in this job");
    const std::string path = kCalibrated + "/inner/" + t + "/poses";
    if (!store.exists(path))
      throw InputError("correct: " + store.path().string() + " has no " + path +
                       " (written before the nested runs' trajectories were kept); run `debias calibrate --force`");
    runs.drives.push_back(&it->second);
    runs.plain_drift.push_back(inner(static_cast<Eigen::Index>(i), 0));
    runs.calibrated.push_back(store.read_poses(path));
  }
  return runs;
}

/// The calibrate stage's file of `seq`, checked complete for this job.
io::H5Store open_calibrated(const Job& job, const std::string& stage, const std::string& seq) {
  io::H5Store store(stage_file(job, seq, kCalibrated), io::H5Store::Mode::kRead);
  if (!store.is_complete(kCalibrated, job.hash("calibrate")))
    throw InputError(stage + " " + seq + ": no complete calibrate stage in " + store.path().string() +
                     "; run `debias calibrate` first");
  return store;
}

/// For `apply`: every training drive's outer run (its odometry with the calibration of all the
/// other training drives), the same procedure a drive without ground truth gets with one drive more.
EvidenceRuns read_outer_runs(const Job& job, const TrainingDrives& drives) {
  EvidenceRuns runs;
  for (const auto& [name, drive] : drives) {
    runs.drives.push_back(&drive);
    runs.plain_drift.push_back(drive_drift(*drive.source, drive.plain));
    runs.calibrated.push_back(open_calibrated(job, "apply", name).read_poses(kCalibrated + "/poses"));
  }
  return runs;
}

/// One way the calibrate stage's runs may correct the held-out drive, with its nested evidence.
struct CalibratedCandidate {
  std::string what;
  CalibrationDecision decision;
  geometry::Vec6 rate = geometry::Vec6::Zero();  ///< the per-metre constant on top (zero: none)
};

/// The test of a candidate as it would be applied: each training drive's plain odometry moved
/// calibrate.scale of the way toward its candidate trajectory, its drift against the plain one.
CalibrationDecision test_as_applied(const Job& job, const EvidenceRuns& runs,
                                    const std::vector<geometry::Trajectory>& candidate) {
  std::vector<double> applied;
  for (std::size_t i = 0; i < runs.drives.size(); ++i)
    applied.push_back(drive_drift(*runs.drives[i]->source,
                                  correction::blend_motions(runs.drives[i]->plain, candidate[i], job.calibrate.scale)));
  return decide_calibration(runs.plain_drift, applied, job.calibrate);
}

/// The calibrated odometry corrected by the remaining error per metre (pooled_error_rate) of
/// the training drives that climb like it (drives_climbing_alike, calibrate.constant_domain_ratio;
/// at least two, else it is not a candidate). The evidence: each training drive that has two such
/// others, its nested run corrected by their rate (their runs saw its equations, never the
/// held-out drive's). It refines the calibration (`base`, refine_decision); `plain` is the
/// held-out drive's odometry.
CalibratedCandidate with_constant(const Job& job, const EvidenceRuns& runs, const CalibrationDecision& base,
                                  const geometry::Trajectory& plain) {
  const bool shrink = job.calibrate.constant_shrink;
  const double ratio = job.calibrate.constant_domain_ratio;
  std::vector<ErrorSum> sums;
  std::vector<double> climbs;
  for (std::size_t i = 0; i < runs.drives.size(); ++i) {
    sums.push_back(error_sum(runs.drives[i]->source->ground_truth_velodyne(), runs.calibrated[i], job.kappa));
    climbs.push_back(mean_climb(runs.drives[i]->plain, job.kappa));
  }
  const auto rate_of = [&](const std::vector<std::size_t>& drives) {
    std::vector<ErrorSum> of;
    for (std::size_t j : drives) of.push_back(sums[j]);
    return pooled_error_rate(of, shrink);
  };
  EvidenceRuns tested;  // the training drives the constant would be applied to, were they held out
  std::vector<geometry::Trajectory> corrected;
  for (std::size_t i = 0; i < runs.drives.size(); ++i) {
    const std::vector<std::size_t> alike = drives_climbing_alike(climbs, climbs[i], ratio, i);
    if (alike.size() < 2) continue;
    tested.drives.push_back(runs.drives[i]);
    tested.plain_drift.push_back(runs.plain_drift[i]);
    tested.calibrated.push_back(runs.calibrated[i]);
    corrected.push_back(with_error_rate(runs.calibrated[i], rate_of(alike), job.cv.dofs, job.kappa));
  }
  static const std::string what =
      "calibration with the remaining error per metre of the training drives climbing alike";
  if (static_cast<int>(tested.drives.size()) + 1 < job.calibrate.min_sequences) {
    CalibratedCandidate none{what, {}, geometry::Vec6::Zero()};
    none.decision.reason =
        fmt::format("{} of the {} training drives have two others climbing within {} times theirs ({} needed)",
                    tested.drives.size(), runs.drives.size(), ratio, job.calibrate.min_sequences - 1);
    return none;
  }
  const double climb = mean_climb(plain, job.kappa);
  const std::vector<std::size_t> alike = drives_climbing_alike(climbs, climb, ratio);
  CalibratedCandidate c{what, refine_decision(base, test_as_applied(job, tested, corrected), job.calibrate),
                        rate_of(alike)};
  if (c.decision.accepted && alike.size() < 2) {
    c.decision.accepted = false;
    c.decision.reason += fmt::format(", but {} training drives climb within {} times its {:.1f} % (two needed)",
                                     alike.size(), ratio, 100 * climb);
  }
  return c;
}

/// Whether a drive is corrected by its odometry rerun with the calibration of drives other than
/// it (calibrate stage), alone or with the per-metre constant on top: where the evidence runs,
/// corrected as the drive would be, pass the test and gained more than the GP correction
/// (`gp_gain`, its gain on comparable evidence). `why` says which and why.
struct CalibratedChoice {
  std::optional<geometry::Trajectory> poses;
  std::string why;
};
CalibratedChoice choose_calibrated(const Job& job, const EvidenceRuns& runs, double gp_gain,
                                   const geometry::Trajectory& plain, const io::H5Store& store) {
  std::vector<CalibratedCandidate> candidates{
      {"calibration", test_as_applied(job, runs, runs.calibrated), geometry::Vec6::Zero()}};
  if (job.calibrate.constant) candidates.push_back(with_constant(job, runs, candidates.front().decision, plain));
  const CalibratedCandidate* best = nullptr;
  std::string weighed;  // every candidate's evidence, so the file says what was passed over too
  for (const CalibratedCandidate& c : candidates) {
    weighed += fmt::format("{}{}: {}", weighed.empty() ? "" : "; ", c.what, c.decision.reason);
    if (c.decision.accepted && (!best || c.decision.mean_gain > best->decision.mean_gain)) best = &c;
  }
  CalibratedChoice out;
  if (!best) {
    out.why = "calibration not applied (" + weighed + ")";
  } else if (job.calibrate.compare_with_gp && best->decision.mean_gain <= gp_gain) {
    out.why = fmt::format("the GP correction, its gain {:.1f} % on the same drives over the {} at scale {} ({})",
                          100 * gp_gain, best->what, job.calibrate.scale, weighed);
  } else {
    out.why = fmt::format("{} applied at scale {} ({})", best->what, job.calibrate.scale, weighed);
    geometry::Trajectory poses = store.read_poses(kCalibrated + "/poses");
    if (!best->rate.isZero()) poses = with_error_rate(poses, best->rate, job.cv.dofs, job.kappa);
    out.poses = correction::blend_motions(plain, poses, job.calibrate.scale);
  }
  return out;
}

/// The held-out drive `seq` of `correct`: decided on its fold's nested runs.
CalibratedChoice calibrated_choice(const Job& job, const io::H5Store& cv, const std::string& seq,
                                   const TrainingDrives& drives) {
  if (!job.calibrate.enabled) return {};
  const io::H5Store store = open_calibrated(job, "correct", seq);
  CalibratedChoice out =
      choose_calibrated(job, read_nested_runs(store, drives), gp_inner_gain(job, cv, seq), drives.at(seq).plain, store);
  spdlog::info("correct {}: {}", seq, out.why);
  return out;
}

/// Algorithm 1 with the cv stage's predictions for the held-out drive `seq`.
geometry::Trajectory gp_corrected(const Job& job, const io::H5Store& cv, const std::string& seq,
                                  const geometry::Trajectory& odom) {
  std::vector<Eigen::VectorXd> means, vars;
  for (Dof d : job.cv.dofs) {
    const std::string g = "cv/" + seq + "/" + to_string(d);
    const auto m = cv.read_vector(g + "/mean"), v = cv.read_vector(g + "/var");
    means.emplace_back(Eigen::Map<const Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(m.size())));
    vars.emplace_back(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
    if (job.cv.selection_gated && !gate_shrinks(correction_from_string(cv.string_attribute(g, "correction")), job.cv))
      vars.back().setZero();
  }
  const std::size_t rows = odom.size() - static_cast<std::size_t>(job.kappa);
  const auto xi = assemble_xi_star(rows, job.cv.dofs, means, vars, job.cv.variance_gate);
  return correction::apply_correction(odom, xi, job.kappa);
}

/// Every training drive with its plain odometry (what the calibrate candidates' tests read).
TrainingDrives read_training_drives(const Job& job, const std::vector<std::shared_ptr<SequenceSource>>& with_truth) {
  TrainingDrives drives;
  for (const auto& s : with_truth) drives[s->name()] = {s.get(), read_odometry(job, s->name())};
  return drives;
}

/// The mean relative drift gain of the cv stage's correction over the outer folds: what the GP
/// gained on drives it was not trained on, the evidence `apply` weighs the calibration against.
double gp_outer_gain(const Job& job, const io::H5Store& cv, const EvidenceRuns& outer) {
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < outer.drives.size(); ++i) {
    const TrainingDrive& d = *outer.drives[i];
    const double plain = outer.plain_drift[i];
    const double gp = drive_drift(*d.source, gp_corrected(job, cv, d.source->name(), d.plain));
    if (!(plain > 0) || !std::isfinite(gp)) continue;
    sum += 1.0 - gp / plain;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace

void run_correct(const StageContext& ctx) {
  const Job& job = ctx.job;
  const std::string cv_identity = read_identity(cv_store_path(job), "cv", "run `debias cv` first");
  io::H5Store cv(cv_store_path(job), io::H5Store::Mode::kRead);
  if (!cv.is_complete("cv", job.hash("cv"))) throw InputError("correct: no complete cv stage in " + cv.path().string());
  const auto with_truth = ctx.with_ground_truth();
  // What the calibrate candidates' tests read, once for every fold.
  const TrainingDrives drives = job.calibrate.enabled ? read_training_drives(job, with_truth) : TrainingDrives{};
  for (const auto& seq : with_truth) {
    Inputs inputs;
    inputs.add("cv", cv_identity);
    inputs.add_file("odometry", stage_file(job, seq->name(), kOdometry), kOdometry, "run `debias odometry` first");
    if (job.calibrate.enabled)
      inputs.add("calibrated", identity_or_none(stage_file(job, seq->name(), kCalibrated), kCalibrated));
    if (!ctx.options.force &&
        is_current(stage_file(job, seq->name(), kCorrected), kCorrected, stage_key(job.hash("correct"), inputs))) {
      spdlog::info("correct {}: complete for this job, skipped", seq->name());
      continue;
    }
    const CalibratedChoice calibrated = calibrated_choice(job, cv, seq->name(), drives);
    if (calibrated.poses) {
      write_corrected(job, *seq, {kCorrected, "correct", "corrected"}, inputs, *calibrated.poses, -1.0, true,
                      calibrated.why);
      continue;
    }
    const auto odom = read_odometry(job, seq->name());
    const auto corrected = gp_corrected(job, cv, seq->name(), odom);
    write_corrected(job, *seq, {kCorrected, "correct", "corrected"}, inputs, corrected, -1.0, false, calibrated.why);
    spdlog::info("correct {}: {} frames corrected with kappa {}", seq->name(), odom.size(), job.kappa);
  }
}

void run_train(const StageContext& ctx) {
  const Job& job = ctx.job;
  const auto gt = ctx.with_ground_truth();
  if (gt.empty()) throw InputError("train needs at least one sequence with ground truth");
  const fs::path path = default_model_path(job);
  const Inputs inputs = training_inputs(job, gt);
  if (!ctx.options.force && is_current(path, "", stage_key(job.hash("cv"), inputs))) {
    spdlog::info("train: {} is complete for this job, skipped", path.string());
    return;
  }
  std::vector<SequenceData> data;
  for (const auto& s : gt) {
    data.push_back(load_sequence_data(job, s->name(), true));
    if (job.cv.select_by_inner_cv) attach_trajectories(*s, data.back());
  }
  std::vector<const SequenceData*> all;
  for (const auto& d : data) all.push_back(&d);
  std::vector<gp::GpModel> models(job.cv.dofs.size());
  std::vector<double> constants(job.cv.dofs.size());
  std::vector<InnerPredictions> inner(job.cv.dofs.size());
  tbb::parallel_for(std::size_t{0}, job.cv.dofs.size(), [&](std::size_t k) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    const std::string& feature = job.cv.features.at(job.cv.dofs[k]);
    stack_training(all, feature, static_cast<int>(job.cv.dofs[k]), job.cv.target_clip, X, y);
    stop_point("train " + to_string(job.cv.dofs[k]) + " (model.h5 is written only when every fit is done)");
    models[k] = gp::fit_gp(X, y, job.cv.gp);
    constants[k] = constant_level(y, all, job.cv.constant);
    if (job.cv.select_by_inner_cv)
      inner[k] = inner_predictions(models[k], all, feature, static_cast<int>(job.cv.dofs[k]), job.cv);
  });
  const std::vector<Selection> selections = job.cv.select_by_inner_cv
                                                ? select_corrections(all, inner, job.kappa, job.cv)
                                                : std::vector<Selection>(job.cv.dofs.size());
  {
    // Written under a temporary name and renamed at commit: a reader never sees half a model.
    io::H5Store store(path, io::H5Store::Mode::kWrite);
    for (std::size_t k = 0; k < models.size(); ++k) gp::save_model(store, to_string(job.cv.dofs[k]), models[k]);
    std::string dofs, feats;
    for (Dof d : job.cv.dofs) {
      // Appended in steps: GCC 12 warns falsely (-Wrestrict) on "," + std::string.
      if (!dofs.empty()) dofs += ',';
      dofs += to_string(d);
      if (!feats.empty()) feats += ',';
      feats += job.cv.features.at(d);
    }
    store.set_attribute("/", "dofs", dofs);
    store.set_attribute("/", "features", feats);
    store.set_attribute("/", "kappa", static_cast<std::int64_t>(job.kappa));
    store.set_attribute("/", "inputs", to_string(job.cv.inputs));
    store.set_attribute("/", "input_smoothing", static_cast<std::int64_t>(job.cv.input_smoothing));
    store.set_attribute("/", "slow_inputs", static_cast<std::int64_t>(job.cv.slow_inputs));
    store.set_attribute("/", "constant_model", to_string(job.cv.constant));
    if (!selections.empty() && std::isfinite(selections.front().validated_effect))
      store.set_attribute("/", "validated_effect", selections.front().validated_effect);
    for (std::size_t k = 0; k < models.size(); ++k) {
      const std::string dof = to_string(job.cv.dofs[k]);
      store.set_attribute("/", "constant_" + dof, constants[k]);
      store.set_attribute("/", "correction_" + dof, to_string(selections[k].choice));
      store.set_attribute("/", "correction_scale_" + dof, selections[k].scale);
      store.set_attribute(
          "/", "correction_reason_" + dof,
          selections[k].reason.empty() ? std::string("stages.cv.selection: always_gp") : selections[k].reason);
      spdlog::info("train {}: correction {} x{:.2g} ({})", dof, to_string(selections[k].choice), selections[k].scale,
                   selections[k].reason);
    }
    store.set_attribute("/", "stage", std::string("train"));
    stamp(store, "/", job.hash("cv"), inputs);
    store.set_attribute("/", "complete", std::int64_t{1});
    store.commit_file();
  }
  spdlog::info("train: {} models fitted on {} sequences -> {}", models.size(), gt.size(), path.string());
}

namespace {

/// What `apply` needs of model.h5: per DOF its feature set, the GP, the selection's choice and
/// factor and the constant candidate; and how the inputs were windowed.
struct TrainedModel {
  std::vector<Dof> dofs;
  std::vector<std::string> features;
  std::vector<gp::GpModel> gps;
  std::vector<Correction> choices;
  std::vector<double> scales;
  /// Per DOF; models written before the constant had a model of its own carry none, and use the
  /// fit's mean target per window.
  std::vector<std::optional<double>> constants;
  ConstantModel constant_model = ConstantModel::kPerWindow;
  int kappa = 0;
  InputWindow window = InputWindow::kFrame;  // models written before windowed inputs existed
  int smoothing = 0;                         // ... or smoothed ones
  int slow_average = 0;                      // ... or slow copies
  /// The largest effect the inner CV validated (Selection::validated_effect); NaN: no limit.
  double validated_effect = std::numeric_limits<double>::quiet_NaN();
};

TrainedModel read_trained_model(const fs::path& path) {
  TrainedModel m;
  io::H5Store meta(path, io::H5Store::Mode::kRead);
  std::stringstream ds(meta.string_attribute("/", "dofs")), fs_(meta.string_attribute("/", "features"));
  for (std::string s; std::getline(ds, s, ',');) m.dofs.push_back(dof_from_string(s));
  for (std::string s; std::getline(fs_, s, ',');) m.features.push_back(s);
  m.kappa = static_cast<int>(meta.int_attribute("/", "kappa"));
  if (meta.has_attribute("/", "inputs")) m.window = input_window_from_string(meta.string_attribute("/", "inputs"));
  if (meta.has_attribute("/", "input_smoothing"))
    m.smoothing = static_cast<int>(meta.int_attribute("/", "input_smoothing"));
  if (meta.has_attribute("/", "slow_inputs")) m.slow_average = static_cast<int>(meta.int_attribute("/", "slow_inputs"));
  if (meta.has_attribute("/", "validated_effect")) m.validated_effect = meta.double_attribute("/", "validated_effect");
  if (meta.has_attribute("/", "constant_model"))
    m.constant_model = constant_model_from_string(meta.string_attribute("/", "constant_model"));
  for (Dof d : m.dofs) {
    // Models written before model selection existed carry no choice: the GP, as then.
    const std::string key = "correction_" + to_string(d);
    m.choices.push_back(meta.has_attribute("/", key) ? correction_from_string(meta.string_attribute("/", key))
                                                     : Correction::kGp);
    const std::string scale_key = "correction_scale_" + to_string(d);  // models before shrinkage: 1
    m.scales.push_back(meta.has_attribute("/", scale_key) ? meta.double_attribute("/", scale_key) : 1.0);
    const std::string constant_key = "constant_" + to_string(d);
    m.constants.push_back(meta.has_attribute("/", constant_key)
                              ? std::optional<double>(meta.double_attribute("/", constant_key))
                              : std::nullopt);
    m.gps.push_back(gp::load_model(path, to_string(d)));
  }
  return m;
}

/// The model's xi* for the windows of one sequence (before the variance gate), and the GP's variance.
void predict_corrections(const TrainedModel& m, const SequenceData& data, std::vector<Eigen::VectorXd>& means,
                         std::vector<Eigen::VectorXd>& vars) {
  means.assign(m.dofs.size(), {});
  vars.assign(m.dofs.size(), {});
  for (std::size_t k = 0; k < m.dofs.size(); ++k) {
    m.gps[k].predict(data.inputs.at(m.features[k]), means[k], vars[k]);
    const Eigen::VectorXd constant = m.constants[k]
                                         ? constant_prediction(*m.constants[k], m.constant_model, data)
                                         : constant_prediction(m.gps[k].y_mean, ConstantModel::kPerWindow, data);
    means[k] = corrected_prediction(constant, m.choices[k], means[k], m.scales[k]);
  }
}

/// Algorithm 1 with model.h5's predictions for `seq`, scaled back to the effect training validated.
geometry::Trajectory model_corrected(const Job& job, const TrainedModel& trained, const SequenceSource& seq) {
  SequenceData data = load_sequence_data(job, seq.name(), false,
                                         std::set<std::string>(trained.features.begin(), trained.features.end()),
                                         trained.window, trained.smoothing, trained.slow_average);
  data.Tr = seq.Tr();                                // the effect is measured in the camera frame, as train measured it
  const geometry::Trajectory& odom = data.odometry;  // read with the inputs
  std::vector<Eigen::VectorXd> means, vars;
  predict_corrections(trained, data, means, vars);
  for (std::size_t k = 0; k < means.size(); ++k)
    if (!gate_shrinks(trained.choices[k], job.cv)) vars[k].setZero();
  const std::size_t rows = odom.size() - static_cast<std::size_t>(trained.kappa);
  const double effect = job.cv.selection_effect_limit > 0 && std::isfinite(trained.validated_effect)
                            ? correction_effect(data, assemble_xi_star(rows, trained.dofs, means, vars, 0.0),
                                                trained.kappa)
                            : std::numeric_limits<double>::quiet_NaN();  // no limit: nothing to measure
  if (const double f = validated_effect_factor(effect, trained.validated_effect, job.cv.selection_effect_limit);
      f < 1.0) {
    for (auto& m : means) m *= f;
    spdlog::info(
        "apply {}: correction scaled by {:.3g}: it would move the trajectory by {:.3g} %, training "
        "validated at most {:.3g} %",
        seq.name(), f, effect, trained.validated_effect);
  }
  const auto xi = assemble_xi_star(rows, trained.dofs, means, vars, job.cv.variance_gate);
  return correction::apply_correction(odom, xi, trained.kappa);
}

/// What apply's calibration decision reads once for all drives without ground truth.
struct ApplyEvidence {
  TrainingDrives drives;
  EvidenceRuns outer;    // points into drives (a map's nodes stay where they are when it moves)
  double gp_gain = 0.0;  // the cv stage's correction's mean gain over the same folds
};
ApplyEvidence read_apply_evidence(const Job& job, const std::vector<std::shared_ptr<SequenceSource>>& with_truth) {
  const io::H5Store cv(cv_store_path(job), io::H5Store::Mode::kRead);
  if (!cv.is_complete("cv", job.hash("cv")))
    throw InputError("apply: stages.calibrate.enabled weighs the calibration against the cv stage's folds, and " +
                     cv.path().string() + " has no complete cv stage; run `debias cv` first");
  ApplyEvidence e;
  e.drives = read_training_drives(job, with_truth);
  e.outer = read_outer_runs(job, e.drives);
  e.gp_gain = gp_outer_gain(job, cv, e.outer);
  return e;
}

}  // namespace

void run_apply(const StageContext& ctx) {
  const Job& job = ctx.job;
  const fs::path model_path = ctx.options.model.value_or(default_model_path(job));
  if (!fs::exists(model_path))
    throw InputError("apply: model '" + model_path.string() + "' does not exist; run `debias train`");
  const TrainedModel trained = read_trained_model(model_path);
  if (trained.kappa != job.kappa) {
    throw InputError("apply: model '" + model_path.string() + "' was trained with kappa " +
                     std::to_string(trained.kappa) + ", the job uses " + std::to_string(job.kappa));
  }
  const std::string model = model_identity(model_path);
  // With the calibrate stage on, the training drives' outer runs are the evidence whether a drive
  // without ground truth takes the calibration of them all, weighed against what the GP gained on
  // the same folds; read when the first sequence needs them.
  const auto with_truth = ctx.with_ground_truth();
  std::optional<ApplyEvidence> evidence;
  for (const auto& seq : ctx.selected()) {
    if (seq->has_ground_truth() && !ctx.options.sequence) continue;  // training sequences: see cv
    Inputs inputs;
    inputs.add("model", model);
    inputs.add_file("extract", stage_file(job, seq->name(), kExtract), kExtract, "run `debias extract` first");
    inputs.add_file("odometry", stage_file(job, seq->name(), kOdometry), kOdometry, "run `debias odometry` first");
    const bool calibrate = job.calibrate.enabled && !seq->has_ground_truth() && with_truth.size() >= 2;
    if (calibrate) {
      inputs.add("decision", job.hash("correct"));  // calibrate's test settings, the cv folds
      inputs.add("calibrated", identity_or_none(stage_file(job, seq->name(), kCalibrated), kCalibrated));
      for (const auto& s : with_truth)
        inputs.add(s->name() + "/calibrated", identity_or_none(stage_file(job, s->name(), kCalibrated), kCalibrated));
    }
    if (!ctx.options.force &&
        is_current(stage_file(job, seq->name(), kApplied), kApplied, stage_key(job.hash("cv"), inputs))) {
      spdlog::info("apply {}: complete for this job, skipped", seq->name());
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::string why;
    if (calibrate) {
      if (!evidence) evidence = read_apply_evidence(job, with_truth);
      const io::H5Store store = open_calibrated(job, "apply", seq->name());
      const CalibratedChoice choice =
          choose_calibrated(job, evidence->outer, evidence->gp_gain, read_odometry(job, seq->name()), store);
      spdlog::info("apply {}: {}", seq->name(), choice.why);
      if (choice.poses) {
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        write_corrected(job, *seq, {kApplied, "apply", "applied"}, inputs, *choice.poses, secs, true, choice.why);
        continue;
      }
      why = choice.why;
    }
    const geometry::Trajectory corrected = model_corrected(job, trained, *seq);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_corrected(job, *seq, {kApplied, "apply", "applied"}, inputs, corrected, secs, false, why);
    const io::H5Store store(stage_file(job, seq->name(), kOdometry), io::H5Store::Mode::kRead);
    const double odo_secs =
        store.has_attribute(kOdometry, "seconds") ? store.double_attribute(kOdometry, "seconds") : 0.0;
    spdlog::info("apply {}: corrected {} frames in {:.3f} s ({:.2f} % of odometry time)", seq->name(), corrected.size(),
                 secs, odo_secs > 0 ? 100.0 * secs / odo_secs : 0.0);
  }
}

}  // namespace debias::pipeline
