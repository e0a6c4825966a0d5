#include <gtest/gtest.h>

#include <cmath>

#include "debias/gp/exact.hpp"
#include "debias/gp/kernel.hpp"
#include "debias/gp/vfe.hpp"
#include "fixture.hpp"

namespace debias::gp {
namespace {

struct Data {
  test::Fixture f = test::load_fixture("sklearn_d3.txt");
  Eigen::MatrixXd X = f["X"];
  Eigen::VectorXd y = f.vec("y");
  Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
};

class VfeFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(VfeFixture, InducingEqualToDataGivesExactLmlAndGradient) {
  const auto f = test::load_fixture(GetParam());
  const Eigen::MatrixXd X = f["X"];
  const Eigen::VectorXd y = f.vec("y");
  const Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
  Eigen::VectorXd ge, gv;
  const double exact = *exact_lml(X, y, h, &ge);
  const double bound = *vfe_bound(X, y, X, h, &gv);
  // Only the 1e-8 sf^2 jitter on K_uu separates them.
  EXPECT_NEAR(bound, exact, 1e-5 * std::abs(exact));
  for (Eigen::Index i = 0; i < ge.size(); ++i) {
    EXPECT_NEAR(gv(i), ge(i), 1e-3 * std::max(1.0, std::abs(ge(i)))) << "component " << i;
  }
}

TEST_P(VfeFixture, BoundBelowExactAndRisesWithM) {
  const auto f = test::load_fixture(GetParam());
  const Eigen::MatrixXd X = f["X"];
  const Eigen::VectorXd y = f.vec("y");
  const Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
  const double exact = *exact_lml(X, y, h);
  double previous = -1e300;
  // Nested inducing sets (k-means++ with one seed is a prefix sequence), so the bound is monotone.
  const Eigen::MatrixXd all = select_inducing_kmeanspp(X, 199, 7);
  for (int m : {5, 10, 20, 40, 80, 160, 199}) {
    const double b = *vfe_bound(X, y, all.topRows(m), h);
    EXPECT_LE(b, exact + 1e-9) << "m = " << m;
    EXPECT_GT(b, previous) << "m = " << m;
    previous = b;
  }
}

INSTANTIATE_TEST_SUITE_P(Gp, VfeFixture, ::testing::Values("sklearn_d3.txt", "sklearn_d16.txt"));

TEST(Vfe, GradientMatchesCentralDifferences) {
  for (const char* file : {"sklearn_d3.txt", "sklearn_d16.txt"}) {
    const auto f = test::load_fixture(file);
    const Eigen::MatrixXd X = f["X"];
    const Eigen::VectorXd y = f.vec("y");
    const Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
    const Eigen::MatrixXd Z = select_inducing_kmeanspp(X, 30, 3);
    Eigen::VectorXd g;
    ASSERT_TRUE(vfe_bound(X, y, Z, h, &g));
    const Eigen::VectorXd p = h.pack();
    const double eps = 1e-5;
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      Eigen::VectorXd a = p, b = p;
      a(i) += eps;
      b(i) -= eps;
      const double fd =
          (*vfe_bound(X, y, Z, Hyperparameters::unpack(a)) - *vfe_bound(X, y, Z, Hyperparameters::unpack(b))) /
          (2 * eps);
      EXPECT_NEAR(g(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << file << " component " << i;
    }
  }
}

TEST(Vfe, PosteriorWithAllPointsMatchesExact) {
  Data d;
  const auto vfe = vfe_posterior(d.X, d.y, d.X, d.h);
  const auto ex = exact_posterior(d.X, d.y, d.h);
  ASSERT_TRUE(vfe && ex);
  const Eigen::MatrixXd K = se_ard(d.X, d.f["Xstar"], d.h);
  const double sf2 = std::exp(2 * d.h.log_sf);
  const Eigen::VectorXd m_exact = K.transpose() * ex->weights, m_vfe = K.transpose() * vfe->weights;
  const Eigen::VectorXd v_exact = (sf2 - K.cwiseProduct(ex->Vinv * K).colwise().sum().array()).matrix();
  const Eigen::VectorXd v_vfe = (sf2 - K.cwiseProduct(vfe->V * K).colwise().sum().array()).matrix();
  EXPECT_LT((m_vfe - m_exact).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((v_vfe - v_exact).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Vfe, KmeansppIsDeterministicAndPicksData) {
  Data d;
  const Eigen::MatrixXd Z1 = select_inducing_kmeanspp(d.X, 20, 11);
  const Eigen::MatrixXd Z2 = select_inducing_kmeanspp(d.X, 20, 11);
  EXPECT_EQ(Z1, Z2);
  for (Eigen::Index k = 0; k < Z1.rows(); ++k) {
    EXPECT_LT((d.X.rowwise() - Z1.row(k)).rowwise().squaredNorm().minCoeff(), 1e-30);
  }
}

}  // namespace
}  // namespace debias::gp
