// VFE in many dimensions from fitrgp's start (l = std(x)): m inducing inputs are far apart in
// 16-D, the bound's gradient drives sf -> 0 first, and the search stops with everything called
// noise. The exact fit on a small subset (GpConfig::vfe_init_subset) gives the bound a start
// near the real optimum (results/gp/README.md, the 16-D CV workload).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "debias/gp/model.hpp"

namespace debias::gp {
namespace {

// y depends smoothly on 2 of 16 standard normal inputs; noise sd 0.3.
void data(int n, unsigned seed, Eigen::MatrixXd& X, Eigen::VectorXd& y) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  X.resize(n, 16);
  y.resize(n);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 16; ++d) X(i, d) = g(rng);
    y(i) = std::sin(1.5 * X(i, 0)) + 0.5 * X(i, 1) + 0.3 * g(rng);
  }
}

double heldout_rmse(const GpConfig& c) {
  Eigen::MatrixXd X, Xt;
  Eigen::VectorXd y, yt;
  data(3000, 1, X, y);
  data(500, 2, Xt, yt);
  const GpModel m = fit_gp(X, y, c);
  return std::sqrt((m.predict_mean(Xt) - yt).squaredNorm() / static_cast<double>(yt.size()));
}

TEST(VfeStart, ExactSubsetStartFindsTheSignalIn16D) {
  GpConfig c;
  c.method = Method::Vfe;
  c.inducing_points = 64;
  c.hyper_subset = 0;
  c.restarts = 1;
  c.vfe_init_subset = 300;
  // Signal sd ~0.85 over noise 0.3: a model that found it is near 0.3, one that did not near 0.9.
  EXPECT_LT(heldout_rmse(c), 0.4);
  c.vfe_init_subset = 0;
  EXPECT_GT(heldout_rmse(c), 0.6) << "fitrgp's start alone no longer fails: the test lost its point";
}

}  // namespace
}  // namespace debias::gp
