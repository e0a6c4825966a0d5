// diagnose: where the odometry's error lives and what could remove it. Answers, from the store
// alone, the questions a correction has to face before anyone trusts it:
//   - which DOF carry the drift: Algorithm 1 fed the true window errors of some DOF (an oracle);
//   - how much is a constant bias: the sequence's own mean error (oracle), and the mean of the
//     other sequences (what a GP without informative inputs predicts: the honest baseline);
//   - how much is slow: the true errors low-passed over 10 kappa frames;
//   - what the features explain: out-of-sample R^2 of a leave-one-sequence-out linear fit of each
//     registered feature set to each DOF, beside the cv stage's GP.
// Writes diagnosis.md and diagnosis.json beside the report.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sstream>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "debias/base/error.hpp"
#include "debias/base/text_file.hpp"
#include "debias/correction/correction.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/stages.hpp"
#include "inputs.hpp"
#include "model_selection.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

struct SequenceInputs {
  std::string name;
  geometry::Trajectory odom, gt;
  geometry::Mat4 Tr;
  Eigen::MatrixXd xi;                             // rows tau = kappa..N-1
  std::map<std::string, Eigen::MatrixXd> inputs;  // the same rows
  std::map<int, Eigen::VectorXd> applied;         // what the correction applied, by DOF index
  std::map<int, Eigen::VectorXd> gp_mean;         // the GP's predictions before model selection
};

using XiRows = std::vector<geometry::Vec6>;

eval::Metrics total_after(const std::vector<SequenceInputs>& seqs, const std::vector<XiRows>& xi, int kappa) {
  std::vector<eval::SequenceMetrics> per;
  for (std::size_t s = 0; s < seqs.size(); ++s) {
    const auto& q = seqs[s];
    const auto traj = xi.empty() ? q.odom : correction::apply_correction(q.odom, xi[s], kappa);
    per.push_back(
        eval::evaluate_sequence(q.name, io::velodyne_to_camera(q.gt, q.Tr), io::velodyne_to_camera(traj, q.Tr)));
  }
  return eval::pool(per).pooled;
}

/// xi* rows keeping the DOF in `mask` of per-sequence matrices `source` (rows tau = kappa..).
std::vector<XiRows> rows_from(const std::vector<Eigen::MatrixXd>& source, const std::array<bool, 6>& mask) {
  std::vector<XiRows> out;
  for (const auto& m : source) {
    XiRows r(static_cast<std::size_t>(m.rows()), geometry::Vec6::Zero());
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (int d = 0; d < 6; ++d)
        if (mask[d]) r[static_cast<std::size_t>(i)](d) = m(i, d);
    out.push_back(std::move(r));
  }
  return out;
}

std::array<bool, 6> mask_of(std::initializer_list<int> dofs) {
  std::array<bool, 6> m{};
  for (int d : dofs) m[d] = true;
  return m;
}

/// moving_average() of every column.
Eigen::MatrixXd low_pass(const Eigen::MatrixXd& m, Eigen::Index window) {
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index c = 0; c < m.cols(); ++c) out.col(c) = moving_average(m.col(c), window);
  return out;
}

/// Out-of-sample R^2 (against the training mean) of a leave-one-sequence-out fit of column `dof`
/// on `predict(train, held_out)`, pooled over folds.
template <typename Predict>
double loso_r2(const std::vector<SequenceInputs>& seqs, int dof, Predict predict) {
  double sse = 0, sst = 0;
  for (std::size_t h = 0; h < seqs.size(); ++h) {
    double mean = 0, n = 0;
    for (std::size_t s = 0; s < seqs.size(); ++s)
      if (s != h) mean += seqs[s].xi.col(dof).sum(), n += static_cast<double>(seqs[s].xi.rows());
    mean /= n;
    const Eigen::VectorXd p = predict(h);
    const auto& y = seqs[h].xi.col(dof);
    sse += (y - p).squaredNorm();
    sst += (y.array() - mean).square().sum();
  }
  return sst > 0 ? 1.0 - sse / sst : NAN;
}

/// Ridge regression (standardised inputs, lambda 1e-3 n) of `dof` on feature set `f`, held out `h`.
Eigen::VectorXd linear_prediction(const std::vector<SequenceInputs>& seqs, const std::string& f, int dof,
                                  std::size_t h) {
  Eigen::Index rows = 0;
  const Eigen::Index cols = seqs[0].inputs.at(f).cols();
  for (std::size_t s = 0; s < seqs.size(); ++s)
    if (s != h) rows += seqs[s].xi.rows();
  Eigen::MatrixXd X(rows, cols + 1);
  Eigen::VectorXd y(rows);
  Eigen::Index at = 0;
  for (std::size_t s = 0; s < seqs.size(); ++s) {
    if (s == h) continue;
    const auto n = seqs[s].xi.rows();
    X.block(at, 0, n, cols) = seqs[s].inputs.at(f);
    y.segment(at, n) = seqs[s].xi.col(dof);
    at += n;
  }
  const Eigen::RowVectorXd mu = X.leftCols(cols).colwise().mean();
  Eigen::RowVectorXd sd = ((X.leftCols(cols).rowwise() - mu).array().square().colwise().mean()).sqrt();
  sd = (sd.array() > 1e-12).select(sd, 1.0);
  X.leftCols(cols) = ((X.leftCols(cols).rowwise() - mu).array().rowwise() / sd.array()).matrix();
  X.col(cols).setOnes();
  Eigen::MatrixXd A = X.transpose() * X;
  A.diagonal().head(cols).array() += 1e-3 * static_cast<double>(rows);
  const Eigen::VectorXd w = A.ldlt().solve(X.transpose() * y);
  const auto& Xh = seqs[h].inputs.at(f);
  Eigen::MatrixXd Z(Xh.rows(), cols + 1);
  Z.leftCols(cols) = ((Xh.rowwise() - mu).array().rowwise() / sd.array()).matrix();
  Z.col(cols).setOnes();
  return Z * w;
}

std::vector<SequenceInputs> load(const StageContext& ctx, const std::vector<std::string>& feature_names) {
  const Job& job = ctx.job;
  std::vector<SequenceInputs> seqs;
  const fs::path cv_path = cv_store_path(job);
  std::optional<io::H5Store> cv;
  if (fs::exists(cv_path)) {
    cv.emplace(cv_path, io::H5Store::Mode::kRead);
    if (!cv->is_complete("cv", job.hash("cv"))) cv.reset();
  }
  for (const auto& seq : ctx.with_ground_truth()) {
    io::H5Store store(job.store_path(seq->name()), io::H5Store::Mode::kRead);
    if (!store.is_complete(kErrors, job.hash("errors", seq->name())))
      throw InputError("diagnose: sequence " + seq->name() + " has no complete errors stage in " +
                       store.path().string());
    SequenceInputs q;
    q.name = seq->name();
    q.odom = store.read_poses(kOdometry + "/poses");
    q.gt = seq->ground_truth_velodyne();
    q.Tr = seq->Tr();
    q.xi = store.read_matrix(kErrors + "/xi");
    for (const auto& f : feature_names) {
      if (!has_frame_inputs(store, f)) continue;  // a store extracted before the feature was registered
      // Scored as the cv stage sees them: averaged over the window when stages.cv.inputs says so.
      q.inputs[f] = window_inputs(read_frame_inputs(store, f, q.name), job.kappa, job.cv.inputs, job.cv.input_smoothing,
                                  job.cv.slow_inputs);
    }
    if (cv) {
      for (Dof d : job.cv.dofs) {
        const std::string g = "cv/" + q.name + "/" + to_string(d);
        const auto as_vector = [](const std::vector<double>& v) {
          return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
        };
        const auto m = as_vector(cv->read_vector(g + "/mean"));
        q.applied[static_cast<int>(d)] = m;
        q.gp_mean[static_cast<int>(d)] = cv->exists(g + "/gp_mean") ? as_vector(cv->read_vector(g + "/gp_mean")) : m;
      }
    }
    seqs.push_back(std::move(q));
  }
  return seqs;
}

/// What diagnose reads: the training sequences' stage files and the cv stage.
Inputs diagnose_inputs(const StageContext& ctx) {
  Inputs inputs = training_inputs(ctx.job, ctx.with_ground_truth());
  inputs.add("cv", identity_or_none(cv_store_path(ctx.job), "cv"));
  return inputs;
}

std::string dof_name(int d) { return to_string(static_cast<Dof>(d)); }

/// Every registered set, the odometry's own inputs, and the job's joined specs ("a+b").
std::vector<std::string> diagnosed_features(const Job& job) {
  std::vector<std::string> names = features::feature_registry().names();
  for (const auto& f : odometry_feature_names()) names.push_back(f);
  for (const auto& [dof, spec] : job.cv.features)
    if (std::ranges::find(names, spec) == names.end()) names.push_back(spec);
  return names;
}

/// The errors themselves: bias against spread, per DOF.
struct ErrorSpread {
  Eigen::Index windows = 0;
  Eigen::RowVectorXd mean, sd;
  Eigen::RowVectorXd sd_of_sequence_means;
};

ErrorSpread error_spread(const std::vector<SequenceInputs>& seqs) {
  ErrorSpread e;
  for (const auto& q : seqs) e.windows += q.xi.rows();
  Eigen::MatrixXd all(e.windows, 6);
  Eigen::Index at = 0;
  for (const auto& q : seqs) all.middleRows(at, q.xi.rows()) = q.xi, at += q.xi.rows();
  e.mean = all.colwise().mean();
  e.sd = ((all.rowwise() - e.mean).array().square().colwise().mean()).sqrt();
  e.sd_of_sequence_means = Eigen::RowVectorXd::Zero(6);
  for (const auto& q : seqs) e.sd_of_sequence_means += (q.xi.colwise().mean() - e.mean).array().square().matrix();
  e.sd_of_sequence_means = (e.sd_of_sequence_means / static_cast<double>(seqs.size())).array().sqrt();
  return e;
}

/// A correction Algorithm 1 is fed: its label and its xi* rows per sequence (empty: none).
struct Variant {
  std::string label;
  std::vector<XiRows> xi;
};

/// The oracles (true errors of some DOF, their slow and constant parts), the constant baseline
/// and, when the cv stage ran, its GP and its correction.
std::vector<Variant> corrections_to_try(const std::vector<SequenceInputs>& seqs, int kappa) {
  std::vector<Eigen::MatrixXd> truth, own_mean, others_mean, slow;
  for (std::size_t s = 0; s < seqs.size(); ++s) {
    truth.push_back(seqs[s].xi);
    own_mean.push_back(seqs[s].xi.colwise().mean().replicate(seqs[s].xi.rows(), 1));
    Eigen::RowVectorXd m = Eigen::RowVectorXd::Zero(6);
    double n = 0;
    for (std::size_t o = 0; o < seqs.size(); ++o)
      if (o != s) m += seqs[o].xi.colwise().sum(), n += static_cast<double>(seqs[o].xi.rows());
    others_mean.push_back((m / n).replicate(seqs[s].xi.rows(), 1));
    slow.push_back(low_pass(seqs[s].xi, 10 * kappa + 1));
  }
  const auto zrp = mask_of({2, 3, 4});
  std::vector<Variant> variants = {
      {"odometry, uncorrected", {}},
      {"oracle z", rows_from(truth, mask_of({2}))},
      {"oracle roll", rows_from(truth, mask_of({3}))},
      {"oracle pitch", rows_from(truth, mask_of({4}))},
      {"oracle z, roll, pitch (the paper's DOF)", rows_from(truth, zrp)},
      {"oracle x, y, yaw", rows_from(truth, mask_of({0, 1, 5}))},
      {"oracle all six", rows_from(truth, mask_of({0, 1, 2, 3, 4, 5}))},
      {fmt::format("oracle z, roll, pitch low-passed over {} frames", 10 * kappa + 1), rows_from(slow, zrp)},
      {"oracle constant: each sequence's own mean error (z, roll, pitch)", rows_from(own_mean, zrp)},
      {"baseline constant: mean error of the other sequences (z, roll, pitch)", rows_from(others_mean, zrp)},
  };
  if (!seqs[0].gp_mean.empty()) {
    const auto stacked = [&](auto member) {
      std::vector<Eigen::MatrixXd> out;
      for (const auto& q : seqs) {
        Eigen::MatrixXd m = Eigen::MatrixXd::Zero(q.xi.rows(), 6);
        for (const auto& [d, v] : q.*member) m.col(d) = v;
        out.push_back(m);
      }
      return rows_from(out, mask_of({0, 1, 2, 3, 4, 5}));
    };
    variants.push_back(
        {"the cv stage's GP, every DOF corrected (no model selection)", stacked(&SequenceInputs::gp_mean)});
    variants.push_back(
        {"the cv stage's correction after model selection (no variance gate)", stacked(&SequenceInputs::applied)});
  }
  return variants;
}

void write_error_spread(std::ostream& md, nlohmann::json& js, const ErrorSpread& e) {
  md << "## The window errors xi (per DOF, all sequences)\n\n";
  md << "| DOF | mean | std | std of the sequence means | mean / std |\n|---|---|---|---|---|\n";
  for (int d = 0; d < 6; ++d) {
    md << fmt::format("| {} | {:.3e} | {:.3e} | {:.3e} | {:+.3f} |\n", dof_name(d), e.mean(d), e.sd(d),
                      e.sd_of_sequence_means(d), e.mean(d) / e.sd(d));
    js["xi"][dof_name(d)] = {
        {"mean", e.mean(d)}, {"std", e.sd(d)}, {"std_of_sequence_means", e.sd_of_sequence_means(d)}};
  }
  md << "\nTranslation in m, rotation in rad, over one window of kappa frames.\n\n";
}

void write_corrections(std::ostream& md, nlohmann::json& js, const std::vector<SequenceInputs>& seqs,
                       const std::vector<Variant>& variants, int kappa) {
  const double uncorrected = total_after(seqs, {}, kappa).t_err_pct;
  md << "## What removing each part of the error would give (Algorithm 1, devkit total)\n\n";
  md << "| correction fed with | t (%) | r (deg/100 m) | change of t |\n|---|---|---|---|\n";
  for (const auto& v : variants) {
    const auto m = total_after(seqs, v.xi, kappa);
    md << fmt::format("| {} | {:.4f} | {:.4f} | {:+.1f} % |\n", v.label, m.t_err_pct, m.r_err_deg_per_100m,
                      100.0 * (m.t_err_pct - uncorrected) / uncorrected);
    js["corrections"].push_back(
        {{"label", v.label}, {"t_err_pct", m.t_err_pct}, {"r_err_deg_per_100m", m.r_err_deg_per_100m}});
  }
  md << "\nOracles use the true errors and bound what any predictor of those DOF could reach; the\n"
        "constant baseline is what a GP whose inputs carry no information converges to.\n\n";
}

void write_feature_r2(std::ostream& md, nlohmann::json& js, const Job& job, const std::vector<SequenceInputs>& seqs,
                      const std::vector<std::string>& feature_names) {
  md << "## What the features explain: out-of-sample R^2 per DOF\n\n";
  md << "Leave-one-sequence-out, pooled over folds, against predicting the training mean (0 = no better than\n"
        "a constant, < 0 = worse). Linear: ridge regression on the standardised feature set. Inputs as the cv\n"
     << fmt::format(
            "stage sees them (stages.cv.inputs = {}{}, input_smoothing = {}, slow_inputs = {}); the job's joined "
            "specs are scored as one set.\n\n",
            to_string(job.cv.inputs),
            job.cv.inputs == InputWindow::kKappa ? ": each averaged over the kappa frames of the window" : "",
            job.cv.input_smoothing, job.cv.slow_inputs);
  md << "| inputs | x | y | z | roll | pitch | yaw |\n|---|---|---|---|---|---|---|\n";
  for (const auto& f : feature_names) {
    if (!seqs[0].inputs.count(f)) continue;
    md << "| linear " << f;
    for (int d = 0; d < 6; ++d) {
      const double r2 = loso_r2(seqs, d, [&](std::size_t h) { return linear_prediction(seqs, f, d, h); });
      md << fmt::format(" | {:+.3f}", r2);
      js["r2_linear"][f][dof_name(d)] = r2;
    }
    md << " |\n";
  }
  if (seqs[0].gp_mean.empty()) return;
  md << "| the cv stage's GP";
  for (int d = 0; d < 6; ++d) {
    if (!seqs[0].gp_mean.count(d)) {
      md << " | ";
      continue;
    }
    const double r2 = loso_r2(seqs, d, [&](std::size_t h) { return seqs[h].gp_mean.at(d); });
    md << fmt::format(" | {:+.3f}", r2);
    js["r2_gp"][dof_name(d)] = r2;
  }
  md << " |\n";
}

}  // namespace

bool diagnose_is_current(const StageContext& ctx) {
  return record_is_current(ctx.job, "diagnose", ctx.job.hash("cv"), diagnose_inputs(ctx),
                           ctx.job.output / "diagnosis.md");
}

void run_diagnose(const StageContext& ctx) {
  const Job& job = ctx.job;
  const Inputs inputs = diagnose_inputs(ctx);
  if (!ctx.options.force && record_is_current(job, "diagnose", job.hash("cv"), inputs, job.output / "diagnosis.md")) {
    spdlog::info("diagnose: complete for this job, skipped");
    return;
  }
  const std::vector<std::string> feature_names = diagnosed_features(job);
  const auto seqs = load(ctx, feature_names);
  if (seqs.size() < 2) throw InputError("diagnose needs at least two sequences with ground truth");
  nlohmann::json js;
  js["job"] = job.name;
  js["kappa"] = job.kappa;
  const ErrorSpread spread = error_spread(seqs);

  std::ostringstream md;
  md << "# debias diagnosis: " << job.name << "\n\n";
  md << fmt::format(
      "Written by `debias diagnose` from the store: {} sequences with ground truth, {} error windows, kappa = {}.\n\n",
      seqs.size(), spread.windows, job.kappa);
  write_error_spread(md, js, spread);
  write_corrections(md, js, seqs, corrections_to_try(seqs, job.kappa), job.kappa);
  write_feature_r2(md, js, job, seqs, feature_names);
  base::write_file_atomically(job.output / "diagnosis.md", md.str());
  base::write_file_atomically(job.output / "diagnosis.json", js.dump(2) + "\n");
  write_record(job, "diagnose", job.hash("cv"), inputs);
  spdlog::info("diagnose: {} and diagnosis.json written", (job.output / "diagnosis.md").string());
}

}  // namespace debias::pipeline
