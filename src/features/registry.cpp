#include "debias/features/registry.hpp"

#include <stdexcept>
#include <utility>

namespace debias::features {

void FeatureRegistry::add(FeatureSpec spec) {
  if (spec.dimension < 1) throw std::invalid_argument("feature '" + spec.name + "': dimension must be >= 1");
  if (!spec.compute) throw std::invalid_argument("feature '" + spec.name + "': no function");
  if (contains(spec.name)) throw std::invalid_argument("feature '" + spec.name + "' is registered twice");
  specs_.push_back(std::move(spec));
}

bool FeatureRegistry::contains(const std::string& name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return true;
  }
  return false;
}

const FeatureSpec& FeatureRegistry::at(const std::string& name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return s;
  }
  std::string known;
  for (const auto& s : specs_) known += (known.empty() ? "" : ", ") + s.name;
  throw std::out_of_range("unknown feature '" + name + "' (known: " + known + ")");
}

std::vector<std::string> FeatureRegistry::names() const {
  std::vector<std::string> out;
  out.reserve(specs_.size());
  for (const auto& s : specs_) out.push_back(s.name);
  return out;
}

namespace {

FeatureRegistry make_builtin() {
  FeatureRegistry r;
  r.add({"normals3", 3, "paper (z, pitch): (1/M) sum over planar keypoints of |n_x|, |n_y|, |n_z|", normals3});
  r.add({"azimuth16", 16, "paper (roll): per 22.5 deg azimuth slice, planar keypoints with |n_z| > 0.9, divided by M",
         azimuth16});
  r.add({"information6", 6,
         "Gelfand 2003: ascending eigenvalues of the point-to-plane information matrix, points scaled by mean range",
         information6});
  r.add({"degeneracy3", 3,
         "Zhang 2016: smallest eigenvalue of the information matrix, of its translation block, of its rotation block",
         degeneracy3});
  r.add({"normal_scatter3", 3, "ascending eigenvalues of the mean n n^T over planar keypoints", normal_scatter3});
  r.add({"normal_histogram10", 10,
         "planar normals: 8 folded horizontal directions (|n_z| < 0.7), 0.7 <= |n_z| < 0.9, |n_z| >= 0.9; over M",
         normal_histogram10});
  r.add({"range_stats6", 6, "keypoint range mean, std, median (m), fraction < 10 m, fraction > 30 m, mean z (m)",
         range_stats6});
  r.add({"counts4", 4, "kept fraction, planar / M, intensity / M, ground fraction of the scan", counts4});
  r.add({"mean_normal3", 3, "(1/M) signed sum of planar normals", mean_normal3});
  r.add({"planar_azimuth16", 16, "per 22.5 deg azimuth slice, planar keypoints divided by M", planar_azimuth16});
  return r;
}

}  // namespace

const FeatureRegistry& feature_registry() {
  static const FeatureRegistry registry = make_builtin();
  return registry;
}

Eigen::VectorXd compute_feature(const std::string& name, const cloud::KeypointCloud& cloud) {
  const FeatureSpec& spec = feature_registry().at(name);
  Eigen::VectorXd x = spec.compute(cloud);
  if (x.size() != spec.dimension) {
    throw std::logic_error("feature '" + name + "' returned " + std::to_string(x.size()) + " values, registered " +
                           std::to_string(spec.dimension));
  }
  return x;
}

}  // namespace debias::features
