#pragma once
// Map sharpness without ground truth: the mean map entropy of Razlaw, Droeschel, Holz, Behnke,
// "Evaluation of registration methods for sparse 3D laser scans" (ECMR 2015), eq. 1-2:
//   h(q_k) = 1/2 ln det(2 pi e Sigma(q_k)),        H = 1/Q sum_k h(q_k)
// where Sigma(q_k) is the sample covariance of the map points within radius r of q_k. A map
// whose scans are misaligned smears each surface over a thicker shell, so its neighbourhood
// covariances and H grow: lower is sharper. H is in nats and depends on the point density and on
// r, so compare maps of the same scans (same points, different trajectories) only.
//
// Queries are every s-th cloud point (s chosen so at most max_queries are used); a query with
// fewer than min_neighbours neighbours (or a singular covariance) is skipped and counted.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::map {

struct EntropyConfig {
  double radius = 0.3;               ///< r [m]
  std::size_t min_neighbours = 10;   ///< fewer neighbours (query included): skipped
  std::size_t max_queries = 200000;  ///< query subsample (every s-th point)
};

struct EntropyResult {
  double mean_entropy = 0.0;   ///< H [nats]; NaN when no query was used
  std::size_t queries = 0;     ///< points asked
  std::size_t used = 0;        ///< of them with enough neighbours and a regular covariance
  double mean_neighbours = 0;  ///< over the used queries
};

/// H of `cloud` (world frame). Parallel over fixed blocks of queries (TBB) with the block sums
/// combined in order, so the result does not depend on the thread count.
EntropyResult mean_map_entropy(const std::vector<Eigen::Vector3f>& cloud, const EntropyConfig& config = {});
/// The same with the query points given (config.max_queries is not used), e.g. to keep the
/// queries away from the border of a synthetic cloud.
EntropyResult mean_map_entropy(const std::vector<Eigen::Vector3f>& cloud, const std::vector<Eigen::Vector3f>& queries,
                               const EntropyConfig& config);

/// Differential entropy 1/2 ln det(2 pi e Sigma) of a 3-D Gaussian (what each query contributes).
double gaussian_entropy(const Eigen::Matrix3d& covariance);

/// Appends every `stride`-th point of a scan (sensor frame) whose range is in [min_range,
/// max_range] to `out`, moved into the world with T_w_s. Used to aggregate the cloud that
/// mean_map_entropy scores: the same stride and ranges for every trajectory keep the points
/// comparable.
void append_world_points(const std::vector<Eigen::Vector3f>& scan, const geometry::Mat4& T_w_s, std::size_t stride,
                         double min_range, double max_range, std::vector<Eigen::Vector3f>& out);

}  // namespace debias::map
