#include "training_data.hpp"

#include <set>

#include "debias/io/error.hpp"
#include "debias/io/store.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {

SequenceData load_sequence_data(const Job& job, const std::string& seq, bool with_errors) {
  io::H5Store store(job.store_path(seq), io::H5Store::Mode::kRead);
  if (!store.is_complete(kExtract, job.hash("extract"))) {
    throw InputError("sequence " + seq + ": " + store.path().string() + " has no complete extract stage for this job");
  }
  SequenceData d;
  d.name = seq;
  std::set<std::string> needed;
  for (const auto& [dof, feature] : job.cv.features) needed.insert(feature);
  const auto kappa = static_cast<Eigen::Index>(job.kappa);
  for (const auto& f : needed) {
    const std::string path = kExtract + "/features/" + f;
    if (!store.exists(path)) {
      throw InputError("sequence " + seq + ": feature set '" + f + "' is not in " + store.path().string());
    }
    const io::RowMatrixXd all = store.read_matrix(path);
    d.frames = static_cast<std::size_t>(all.rows());
    if (all.rows() <= kappa) {
      throw InputError("sequence " + seq + ": " + std::to_string(all.rows()) +
                       " frames, fewer than kappa + 1 = " + std::to_string(kappa + 1));
    }
    d.inputs[f] = all.bottomRows(all.rows() - kappa);
  }
  if (with_errors) {
    if (!store.is_complete(kErrors, job.hash("errors"))) {
      throw InputError("sequence " + seq + ": no complete errors stage in " + store.path().string());
    }
    d.xi = store.read_matrix(kErrors + "/xi");
  }
  return d;
}

void attach_trajectories(const Job& job, const SequenceSource& source, SequenceData& d) {
  d.odometry = read_odometry(job, d.name);
  d.ground_truth = source.ground_truth_velodyne();
  d.Tr = source.Tr();
}

void stack(const std::vector<const SequenceData*>& parts, const std::string& feature, int dof, Eigen::MatrixXd& X,
           Eigen::VectorXd& y) {
  Eigen::Index rows = 0, cols = 0;
  for (const auto* p : parts) {
    rows += p->inputs.at(feature).rows();
    cols = p->inputs.at(feature).cols();
  }
  X.resize(rows, cols);
  y.resize(rows);
  Eigen::Index at = 0;
  for (const auto* p : parts) {
    const auto& in = p->inputs.at(feature);
    X.middleRows(at, in.rows()) = in;
    if (p->xi.size() > 0) y.segment(at, in.rows()) = p->xi.col(dof);
    at += in.rows();
  }
}

}  // namespace debias::pipeline
