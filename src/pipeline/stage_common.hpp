#pragma once
// Helpers shared by the cv, correct, train, apply and report stages.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"
#include "debias/gp/model.hpp"
#include "debias/io/store.hpp"
#include "debias/pipeline/dataset.hpp"
#include "debias/pipeline/job.hpp"
#include "debias/pipeline/stages.hpp"
#include "stage_files.hpp"

namespace debias::pipeline {

inline fs::path cv_store_path(const Job& job) { return job.store_dir() / "cv.h5"; }
inline fs::path default_model_path(const Job& job) { return job.output / "model.h5"; }

/// What the extract stage's key covers besides its settings: the sequence's input data and the
/// keypoint layout it writes (a store of another layout is extracted again). One function, so
/// the stage and the status of its unit (unit_status.cpp) agree.
Inputs extract_inputs(const SequenceSource& seq);

/// What the cv and train stages read: the extract, odometry and errors files of each sequence.
Inputs training_inputs(const Job& job, const std::vector<std::shared_ptr<SequenceSource>>& seqs);

/// store/<stage>.h5: the record of a run-level stage whose results are text files (report,
/// diagnose), holding only its keys.
inline fs::path record_path(const Job& job, const std::string& stage) { return job.store_dir() / (stage + ".h5"); }
/// True when the record of `stage` carries the key of `settings_hash` and `inputs` and `output` exists.
bool record_is_current(const Job& job, const std::string& stage, const std::string& settings_hash, const Inputs& inputs,
                       const fs::path& output);
void write_record(const Job& job, const std::string& stage, const std::string& settings_hash, const Inputs& inputs);

/// True when the report (diagnose) record is current for what the stage would read now
/// (stage_report.cpp, stage_diagnose.cpp): what `debias status` and `debias submit` ask.
bool report_is_current(const StageContext& ctx);
bool diagnose_is_current(const StageContext& ctx);
/// The state of the cv fold holding out `seq` (stage_cv.cpp): complete, stale or missing.
std::string fold_state(const StageContext& ctx, const std::string& seq);

/// The odometry trajectory (T_w_velo) of `seq`; InputError when its stage is not complete.
geometry::Trajectory read_odometry(const Job& job, const std::string& seq);

/// Writes mean, variance and hyperparameters of one prediction under `group`.
void write_prediction(io::H5Store& store, const std::string& group, const Eigen::VectorXd& mean,
                      const Eigen::VectorXd& var, const gp::GpModel& model, const std::string& feature);

/// The variance gate's factor for a predicted mean m of variance var: m^2 / (m^2 + gate var)
/// (1 at gate 0, the paper's setting).
inline double variance_gate_weight(double m, double var, double gate) {
  return gate > 0.0 ? m * m / (m * m + gate * var + 1e-300) : 1.0;
}

/// xi* rows (tau = kappa..N-1) from per-DOF predicted means, optionally shrunk where the GP is
/// unsure: w = variance_gate_weight(m, var, gate).
std::vector<geometry::Vec6> assemble_xi_star(std::size_t rows, const std::vector<Dof>& dofs,
                                             const std::vector<Eigen::VectorXd>& means,
                                             const std::vector<Eigen::VectorXd>& vars, double gate);

}  // namespace debias::pipeline
