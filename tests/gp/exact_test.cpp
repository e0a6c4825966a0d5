#include <gtest/gtest.h>

#include <cmath>

#include "debias/gp/exact.hpp"
#include "debias/gp/kernel.hpp"
#include "debias/gp/model.hpp"
#include "fixture.hpp"

namespace debias::gp {
namespace {

double rel(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

class SklearnFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(SklearnFixture, LmlAndGradientMatchSklearn) {
  const auto f = test::load_fixture(GetParam());
  const Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
  Eigen::VectorXd g;
  const auto lml = exact_lml(f["X"], f.vec("y"), h, &g);
  ASSERT_TRUE(lml.has_value());
  EXPECT_LT(rel(*lml, f.scalar("lml_fixed")), 1e-9) << *lml << " vs " << f.scalar("lml_fixed");
  const Eigen::VectorXd gs = test::grad_to_sklearn(g);
  const Eigen::VectorXd ref = f.vec("grad_fixed");
  ASSERT_EQ(gs.size(), ref.size());
  for (Eigen::Index i = 0; i < ref.size(); ++i) EXPECT_LT(rel(gs(i), ref(i)), 1e-9) << "component " << i;
}

TEST_P(SklearnFixture, PredictionMatchesSklearn) {
  const auto f = test::load_fixture(GetParam());
  const Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
  const auto post = exact_posterior(f["X"], f.vec("y"), h);
  ASSERT_TRUE(post.has_value());
  GpModel model;
  model.method = Method::Exact;
  model.hyper_std = h;
  model.x_mean = Eigen::RowVectorXd::Zero(f["X"].cols());
  model.x_scale = Eigen::RowVectorXd::Ones(f["X"].cols());
  model.basis = f["X"];
  model.weights = post->weights;
  model.V = post->Vinv;
  Eigen::VectorXd mean, var;
  model.predict(f["Xstar"], mean, var);
  const Eigen::VectorXd ref_mean = f.vec("mean_fixed"), ref_std = f.vec("std_fixed");
  // sklearn's std includes the WhiteKernel noise on the diagonal.
  const Eigen::VectorXd sd = (var.array() + model.noise_variance()).sqrt();
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    EXPECT_LT(rel(mean(i), ref_mean(i)), 1e-9) << i;
    EXPECT_LT(std::abs(sd(i) - ref_std(i)) / ref_std(i), 1e-9) << i;
  }
  EXPECT_LT((model.predict_mean(f["Xstar"]) - mean).norm(), 1e-12);
}

TEST_P(SklearnFixture, GradientMatchesCentralDifferences) {
  const auto f = test::load_fixture(GetParam());
  Hyperparameters h = test::from_sklearn(f.vec("theta_fixed"));
  Eigen::VectorXd g;
  ASSERT_TRUE(exact_lml(f["X"], f.vec("y"), h, &g));
  const Eigen::VectorXd p = h.pack();
  const double eps = 1e-5;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    Eigen::VectorXd a = p, b = p;
    a(i) += eps;
    b(i) -= eps;
    const double fd = (*exact_lml(f["X"], f.vec("y"), Hyperparameters::unpack(a)) -
                       *exact_lml(f["X"], f.vec("y"), Hyperparameters::unpack(b))) /
                      (2 * eps);
    EXPECT_NEAR(g(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "component " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Gp, SklearnFixture, ::testing::Values("sklearn_d3.txt", "sklearn_d16.txt"));

TEST(Kernel, MatchesDirectFormula) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(7, 3) * 5.0, B = Eigen::MatrixXd::Random(5, 3) * 5.0;
  A.col(0).array() += 1000.0;  // offset inputs: the centred expansion must not cancel
  B.col(0).array() += 1000.0;
  Hyperparameters h;
  h.log_length = Eigen::Vector3d(0.1, -0.3, 0.7);
  h.log_sf = 0.2;
  const Eigen::MatrixXd K = se_ard(A, B, h);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) {
      const double r2 = ((A.row(i) - B.row(j)).array() / h.log_length.array().exp().transpose()).square().sum();
      EXPECT_NEAR(K(i, j), std::exp(0.4) * std::exp(-0.5 * r2), 1e-12);
    }
}

TEST(ExactLml, DuplicatePointsWithTinyNoiseUseJitterOrFail) {
  Eigen::MatrixXd X(4, 1);
  X << 0.0, 0.0, 0.0, 1.0;
  Eigen::VectorXd y(4);
  y << 1.0, 1.0, 1.0, 0.0;
  Hyperparameters h;
  h.log_length = Eigen::VectorXd::Zero(1);
  h.log_sn = std::log(1e-12);
  const auto lml = exact_lml(X, y, h);
  ASSERT_TRUE(lml.has_value());  // rescued by jitter
  EXPECT_TRUE(std::isfinite(*lml));
  h.log_sn = std::log(1e300);  // sn^2 overflows: not positive definite in floating point
  EXPECT_FALSE(exact_lml(X, y, h).has_value());
}

}  // namespace
}  // namespace debias::gp
