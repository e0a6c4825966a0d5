#include <random>
#include <vector>

#include "debias/gp/vfe.hpp"

namespace debias::gp {

Eigen::MatrixXd select_inducing_kmeanspp(const Eigen::MatrixXd& X, int m, std::uint64_t seed) {
  const Eigen::Index n = X.rows();
  if (m >= n) return X;
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Index> chosen;
  chosen.reserve(static_cast<std::size_t>(m));
  chosen.push_back(static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(n)));
  // d2(i): squared distance from row i to the nearest chosen centre (updated incrementally).
  Eigen::VectorXd d2 = (X.rowwise() - X.row(chosen[0])).rowwise().squaredNorm();
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  while (static_cast<int>(chosen.size()) < m) {
    const double total = d2.sum();
    Eigen::Index next = 0;
    if (total <= 0.0) break;  // fewer distinct points than m
    double u = unif(rng) * total;
    for (next = 0; next < n - 1; ++next) {
      u -= d2(next);
      if (u <= 0.0) break;
    }
    chosen.push_back(next);
    d2 = d2.cwiseMin((X.rowwise() - X.row(next)).rowwise().squaredNorm());
  }
  Eigen::MatrixXd Z(static_cast<Eigen::Index>(chosen.size()), X.cols());
  for (std::size_t k = 0; k < chosen.size(); ++k) Z.row(static_cast<Eigen::Index>(k)) = X.row(chosen[k]);
  return Z;
}

}  // namespace debias::gp
