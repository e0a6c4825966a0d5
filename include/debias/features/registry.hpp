#pragma once
// Per-frame feature vectors for the GP (paper, section "Input features"), and a registry of
// candidate feature sets so they can be compared by cross-validation. A candidate is one small
// function KeypointCloud -> Eigen::VectorXd of fixed dimension.
//
// Notation: M = number of keypoints of the frame, P = planar keypoints (Keypoint::planar(),
// ground ones included: a lane marking kept for its intensity still has a measured normal),
// n = (n_x, n_y, n_z) unit normals in the sensor frame (x forward, y left, z up).
// Every feature of an empty cloud is the zero vector.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "debias/cloud/keypoint.hpp"

namespace debias::features {

/// One candidate feature set.
struct FeatureSpec {
  std::string name;
  int dimension = 0;
  std::string description;
  std::function<Eigen::VectorXd(const cloud::KeypointCloud&)> compute;
};

/// Name -> feature set, in a fixed order (registration order).
class FeatureRegistry {
 public:
  /// Adds a feature set; throws std::invalid_argument on a duplicate name or a dimension < 1.
  void add(FeatureSpec spec);
  /// Throws std::out_of_range naming the unknown feature and the known ones.
  [[nodiscard]] const FeatureSpec& at(const std::string& name) const;
  [[nodiscard]] bool contains(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> names() const;
  [[nodiscard]] const std::vector<FeatureSpec>& specs() const { return specs_; }

 private:
  std::vector<FeatureSpec> specs_;
};

/// The built-in feature sets (built once, thread-safe to read):
///  normals3       paper, z and pitch: (1/M) [sum_P |n_x|, sum_P |n_y|, sum_P |n_z|]
///  azimuth16      paper, roll: slice s = 0..15 of the keypoint azimuth atan2(y, x) in [0, 2 pi)
///                 (slice s covers [s, s+1) * 22.5 deg, counter-clockwise from x forward);
///                 entry s = #{planar keypoints in s with |n_z| > kVerticalNormalCos} / M
///  ... and the candidates listed by feature_registry().names(); see registry.cpp.
const FeatureRegistry& feature_registry();

/// feature_registry().at(name).compute(cloud); the result has the registered dimension.
Eigen::VectorXd compute_feature(const std::string& name, const cloud::KeypointCloud& cloud);

/// "Normal points along z" for azimuth16: |n_z| > cos(25.8 deg) = 0.9.
inline constexpr double kVerticalNormalCos = 0.9;

// The feature functions themselves, callable directly.
Eigen::VectorXd normals3(const cloud::KeypointCloud& cloud);
Eigen::VectorXd azimuth16(const cloud::KeypointCloud& cloud);
/// Gelfand et al. 2003: eigenvalues (ascending) of the point-to-plane information matrix
///   H = (1/P) sum_P [p' x n; n] [p' x n; n]^T,   p' = p / L,  L = mean range of the planar keypoints,
/// the scaling Gelfand uses so rotation and translation entries are commensurate (6-D).
Eigen::VectorXd information6(const cloud::KeypointCloud& cloud);
/// Zhang et al. 2016 degeneracy factor: the smallest eigenvalue of H above (1-D); also the
/// smallest eigenvalues of the translation and rotation blocks of H separately (3-D total).
Eigen::VectorXd degeneracy3(const cloud::KeypointCloud& cloud);
/// Eigenvalues (ascending) of (1/P) sum_P n n^T: how evenly planar normals cover the three
/// translation directions (3-D).
Eigen::VectorXd normal_scatter3(const cloud::KeypointCloud& cloud);
/// Normal-direction histogram (10-D, / M): 8 bins of the normal's horizontal direction
/// atan2(n_y, n_x) folded to [0, 180) deg (a wall constrains along +-n alike) for near-vertical
/// surfaces (|n_z| < 0.7), then 0.7 <= |n_z| < 0.9, then |n_z| >= 0.9.
Eigen::VectorXd normal_histogram10(const cloud::KeypointCloud& cloud);
/// Keypoint range statistics (6-D): mean, standard deviation, median range (m), fractions of
/// keypoints closer than 10 m and farther than 30 m, and mean height z (m).
Eigen::VectorXd range_stats6(const cloud::KeypointCloud& cloud);
/// Counts (4-D): M / input points, P / M, intensity keypoints / M, ground points / input points.
Eigen::VectorXd counts4(const cloud::KeypointCloud& cloud);
/// Signed mean normal of planar keypoints (1/M) sum_P n (3-D): asymmetry of the scene.
Eigen::VectorXd mean_normal3(const cloud::KeypointCloud& cloud);
/// azimuth16 without the normal test: planar keypoints per slice / M (16-D).
Eigen::VectorXd planar_azimuth16(const cloud::KeypointCloud& cloud);

}  // namespace debias::features
