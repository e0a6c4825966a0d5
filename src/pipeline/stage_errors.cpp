// errors: kappa-window odometry errors against ground truth (paper, "Odometry Error Evaluation").
#include <spdlog/spdlog.h>

#include "debias/base/error.hpp"
#include "debias/correction/correction.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/stages.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

std::vector<correction::Vec6> kappa_errors(const SequenceSource& seq, const geometry::Trajectory& odom, int kappa) {
  try {
    return correction::kappa_window_errors(seq.ground_truth_velodyne(), odom, kappa);
  } catch (const InputError& e) {
    throw InputError("errors " + seq.name() + ": " + e.what());
  }
}

}  // namespace

void run_errors(const StageContext& ctx) {
  const Job& job = ctx.job;
  for (const auto& seq : ctx.selected()) {
    if (!seq->has_ground_truth()) continue;
    const std::string hash = job.hash("errors", seq->name());
    const fs::path in = stage_file(job, seq->name(), kOdometry), out = stage_file(job, seq->name(), kErrors);
    Inputs inputs;
    inputs.add_file("odometry", in, kOdometry, "run `debias odometry` first");
    if (!ctx.options.force && is_current(out, kErrors, stage_key(hash, inputs))) {
      spdlog::info("errors {}: complete for this job, skipped", seq->name());
      continue;
    }
    const io::H5Store odometry(in, io::H5Store::Mode::kRead);
    if (!odometry.is_complete(kOdometry, job.hash("odometry", seq->name()))) {
      throw InputError("errors " + seq->name() + ": no complete odometry in " + odometry.path().string() +
                       "; run `debias odometry` first");
    }
    const auto odom = odometry.read_poses(kOdometry + "/poses");
    const auto xi = kappa_errors(*seq, odom, job.kappa);
    io::RowMatrixXd m(static_cast<Eigen::Index>(xi.size()), 6);
    for (std::size_t i = 0; i < xi.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = xi[i].transpose();
    io::H5Store store = begin_stage_file(out, kErrors, "errors", hash, inputs);
    store.write(kErrors + "/xi", m,
                {"m|m|m|rad|rad|rad", "velodyne",
                 "row i is tau = kappa + i: xi = ln(T_gt(tau,tau-kappa) T_odom(tau,tau-kappa)^-1)^vee = [rho; phi]"});
    store.set_attribute(kErrors, "kappa", static_cast<std::int64_t>(job.kappa));
    store.set_attribute(kErrors, "first_frame", static_cast<std::int64_t>(job.kappa));
    publish_stage_file(store, kErrors, job, seq->name());
    const Eigen::RowVectorXd mean = m.colwise().mean();
    spdlog::info("errors {}: kappa {}, mean xi = [{:.2e} {:.2e} {:.2e} | {:.2e} {:.2e} {:.2e}]", seq->name(), job.kappa,
                 mean(0), mean(1), mean(2), mean(3), mean(4), mean(5));
  }
}

}  // namespace debias::pipeline
