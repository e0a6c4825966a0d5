// The VFE bound on inputs where two sim-kitti fits once returned impossible values (+3.4e5,
// +1.7e6): histogram features with exact ties and length scales of e^-14..e^-40, where the
// kernel's |a|^2 + |b|^2 - 2 a.b expansion cancels catastrophically (scripts/gp_hard_fixture.py).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <vector>

#include "debias/gp/exact.hpp"
#include "debias/gp/kernel.hpp"
#include "debias/gp/vfe.hpp"
#include "fixture.hpp"

namespace debias::gp {
namespace {

struct Hard {
  test::Fixture f = test::load_fixture("vfe_hard_azimuth16.txt");
  Eigen::MatrixXd X = f["X"];
  Eigen::VectorXd y = f.vec("y");
  Hyperparameters failed(int k) const { return Hyperparameters::unpack(f["theta"].row(k).transpose()); }
};

// k(a, b) by direct differences in long double: the reference.
double reference_kernel(const Eigen::RowVectorXd& a, const Eigen::RowVectorXd& b, const Hyperparameters& h) {
  long double d2 = 0;
  for (Eigen::Index d = 0; d < a.size(); ++d) {
    const long double r = (static_cast<long double>(a(d)) - b(d)) / std::exp(static_cast<long double>(h.log_length(d)));
    d2 += r * r;
  }
  return static_cast<double>(std::exp(2.0L * h.log_sf - 0.5L * d2));
}

// The exact LML with the reference kernel: independent of se_ard.
double reference_lml(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Hyperparameters& h) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) K(i, j) = K(j, i) = reference_kernel(X.row(i), X.row(j), h);
  K.diagonal().array() += std::exp(2 * h.log_sn);
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  EXPECT_EQ(llt.info(), Eigen::Success);
  const Eigen::VectorXd a = llt.solve(y);
  const Eigen::MatrixXd L = llt.matrixL();
  return -0.5 * y.dot(a) - L.diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * std::log(2 * M_PI);
}

TEST(VfeHard, KernelMatchesDirectDifferencesAtExtremeLengthScales) {
  const Hard c;
  for (int k = 0; k < 2; ++k) {
    const Hyperparameters h = c.failed(k);
    const double sf2 = std::exp(2 * h.log_sf);
    const Eigen::MatrixXd A = c.X.topRows(60), B = c.X.bottomRows(80);
    const Eigen::MatrixXd Kab = se_ard(A, B, h), Kaa = se_ard(A, A, h);
    double worst = 0;
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      EXPECT_NEAR(Kaa(i, i), sf2, 1e-14 * sf2) << "hyper " << k << " row " << i;
      for (Eigen::Index j = 0; j < B.rows(); ++j)
        worst = std::max(worst, std::abs(Kab(i, j) - reference_kernel(A.row(i), B.row(j), h)));
    }
    EXPECT_LT(worst, 1e-12 * sf2) << "hyper " << k;
  }
}

TEST(VfeHard, BoundNeverExceedsExactLml) {
  const Hard c;
  for (int k = 0; k < 2; ++k) {
    const Hyperparameters h = c.failed(k);
    const double reference = reference_lml(c.X, c.y, h);
    const auto exact = exact_lml(c.X, c.y, h);
    ASSERT_TRUE(exact) << "hyper " << k;
    EXPECT_NEAR(*exact, reference, 1e-9 * std::abs(reference)) << "hyper " << k;
    // k-means++ inducing inputs, a plain prefix of the data, and the data itself (exact ties:
    // the fixture holds three identical empty-histogram rows).
    std::vector<Eigen::MatrixXd> sets{Eigen::MatrixXd(c.X.topRows(150)), c.X};
    for (int seed = 0; seed < 8; ++seed) sets.push_back(select_inducing_kmeanspp(c.X, 128, seed));
    for (const Eigen::MatrixXd& Z : sets) {
      const auto bound = vfe_bound(c.X, c.y, Z, h);
      if (!bound) continue;  // a failed evaluation is allowed; an impossible value is not
      EXPECT_LE(*bound, reference + 1e-6 * std::abs(reference)) << "hyper " << k << ", m = " << Z.rows();
    }
  }
}

// Length scales halfway to the failure: the analytic gradient still matches finite differences.
TEST(VfeHard, GradientMatchesCentralDifferencesWithShortLengthScales) {
  const Hard c;
  Hyperparameters h = c.failed(0);
  h.log_length = (0.5 * h.log_length.array()).max(-6.0).matrix();
  const Eigen::MatrixXd Z = select_inducing_kmeanspp(c.X, 40, 5);
  Eigen::VectorXd g;
  ASSERT_TRUE(vfe_bound(c.X, c.y, Z, h, &g));
  const Eigen::VectorXd p = h.pack();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double eps = 1e-5;
    Eigen::VectorXd a = p, b = p;
    a(i) += eps;
    b(i) -= eps;
    const double fd =
        (*vfe_bound(c.X, c.y, Z, Hyperparameters::unpack(a)) - *vfe_bound(c.X, c.y, Z, Hyperparameters::unpack(b))) /
        (2 * eps);
    EXPECT_NEAR(g(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "component " << i;
  }
}

}  // namespace
}  // namespace debias::gp
