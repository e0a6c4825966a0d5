#include "stage_common.hpp"

#include <cmath>

#include "debias/base/error.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {

Inputs extract_inputs(const SequenceSource& seq) {
  Inputs inputs;
  inputs.add("data", seq.input_identity());
  inputs.add("keypoint_columns", std::to_string(kKeypointColumns));
  inputs.add("keypoint_revision", std::to_string(kKeypointRevision));
  return inputs;
}

Inputs training_inputs(const Job& job, const std::vector<std::shared_ptr<SequenceSource>>& seqs) {
  Inputs inputs;
  for (const auto& s : seqs) {
    const std::string& n = s->name();
    inputs.add_file(n + "/extract", stage_file(job, n, kExtract), kExtract, "run `debias extract` first");
    inputs.add_file(n + "/odometry", stage_file(job, n, kOdometry), kOdometry, "run `debias odometry` first");
    inputs.add_file(n + "/errors", stage_file(job, n, kErrors), kErrors, "run `debias errors` first");
  }
  return inputs;
}

bool record_is_current(const Job& job, const std::string& stage, const std::string& settings_hash, const Inputs& inputs,
                       const fs::path& output) {
  return fs::exists(output) && is_current(record_path(job, stage), stage, stage_key(settings_hash, inputs));
}

void write_record(const Job& job, const std::string& stage, const std::string& settings_hash, const Inputs& inputs) {
  io::H5Store record = begin_stage_file(record_path(job, stage), stage, stage, settings_hash, inputs);
  record.commit_group(stage);
}

geometry::Trajectory read_odometry(const Job& job, const std::string& seq) {
  const fs::path file = stage_file(job, seq, kOdometry);
  if (!fs::exists(file)) throw InputError("sequence " + seq + ": no odometry (" + file.string() + ")");
  const io::H5Store store(file, io::H5Store::Mode::kRead);
  if (!store.is_complete(kOdometry, job.hash("odometry", seq))) {
    throw InputError("sequence " + seq + ": no complete odometry in " + store.path().string());
  }
  return store.read_poses(kOdometry + "/poses");
}

void write_prediction(io::H5Store& store, const std::string& group, const Eigen::VectorXd& mean,
                      const Eigen::VectorXd& var, const gp::GpModel& model, const std::string& feature) {
  store.write(group + "/mean", std::vector<double>(mean.data(), mean.data() + mean.size()),
              {"m or rad", "velodyne", "predicted xi_err component, row i is tau = kappa + i"});
  store.write(group + "/var", std::vector<double>(var.data(), var.data() + var.size()),
              {"m^2 or rad^2", "velodyne", "predictive variance of the latent f"});
  const gp::Hyperparameters h = model.hyper();
  std::vector<double> ls(static_cast<std::size_t>(h.log_length.size()));
  for (std::size_t i = 0; i < ls.size(); ++i) ls[i] = std::exp(h.log_length(static_cast<Eigen::Index>(i)));
  store.write(group + "/length_scales", ls, {"feature units", "none", "SE-ARD length scale per input dimension"});
  store.set_attribute(group, "sigma_f", std::exp(h.log_sf));
  store.set_attribute(group, "sigma_n", std::exp(h.log_sn));
  store.set_attribute(group, "objective", model.objective);
  store.set_attribute(group, "n_train", static_cast<std::int64_t>(model.n_train));
  store.set_attribute(group, "method", gp::to_string(model.method));
  store.set_attribute(group, "feature", feature);
}

std::vector<geometry::Vec6> assemble_xi_star(std::size_t rows, const std::vector<Dof>& dofs,
                                             const std::vector<Eigen::VectorXd>& means,
                                             const std::vector<Eigen::VectorXd>& vars, double gate) {
  std::vector<geometry::Vec6> xi(rows, geometry::Vec6::Zero());
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    const int d = static_cast<int>(dofs[k]);
    for (std::size_t i = 0; i < rows; ++i) {
      const auto at = static_cast<Eigen::Index>(i);
      const double m = means[k](at);
      xi[i](d) = (gate > 0.0 ? variance_gate_weight(m, vars[k](at), gate) : 1.0) * m;
    }
  }
  return xi;
}

}  // namespace debias::pipeline
