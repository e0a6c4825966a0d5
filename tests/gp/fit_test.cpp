#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "debias/base/error.hpp"
#include "debias/gp/exact.hpp"
#include "debias/gp/model.hpp"
#include "debias/gp/model_io.hpp"
#include "fixture.hpp"

namespace debias::gp {
namespace {

// The fixture's sklearn fit starts from MATLAB's default start, which is also our first start.
GpConfig sklearn_like() {
  GpConfig c;
  c.method = Method::Exact;
  c.standardize = false;
  c.restarts = 1;
  c.noise_floor = 0.0;
  c.length_prior_sd = 0.0;
  c.max_iterations = 1000;
  return c;
}

class SklearnOptimum : public ::testing::TestWithParam<const char*> {};

TEST_P(SklearnOptimum, OptimizedLmlAtLeastSklearns) {
  const auto f = test::load_fixture(GetParam());
  const GpModel model = fit_gp(f["X"], f.vec("y"), sklearn_like());
  const double ref = f.scalar("lml_opt");
  EXPECT_GE(model.objective, ref - 1e-3) << "sklearn " << ref;
  // Our start equals sklearn's start.
  const Hyperparameters s = test::from_sklearn(f.vec("start"));
  EXPECT_NEAR(*exact_lml(f["X"], f.vec("y"), model.hyper()), model.objective, 1e-9 * std::abs(model.objective));
  EXPECT_EQ(s.dim(), model.hyper().dim());
}

INSTANTIATE_TEST_SUITE_P(Gp, SklearnOptimum, ::testing::Values("sklearn_d3.txt", "sklearn_d16.txt"));

// y = sin(2 x0) + 0.1 noise, with an irrelevant second input and raw units far from 1.
void synthetic(int n, Eigen::MatrixXd& X, Eigen::VectorXd& y, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  X.resize(n, 2);
  y.resize(n);
  for (int i = 0; i < n; ++i) {
    X(i, 0) = 100.0 + 10.0 * g(rng);
    X(i, 1) = 1e-3 * g(rng);
    y(i) = 50.0 + 5.0 * std::sin(0.2 * (X(i, 0) - 100.0)) + 0.5 * g(rng);
  }
}

TEST(Fit, StandardizedFitReportsRawUnits) {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  synthetic(300, X, y, 5);
  GpConfig c;
  c.method = Method::Exact;
  const GpModel m = fit_gp(X, y, c);
  const Hyperparameters h = m.hyper();
  EXPECT_NEAR(std::exp(h.log_sn), 0.5, 0.1);  // true noise 0.5 in y units
  EXPECT_GT(std::exp(h.log_length(0)), 2.0);  // x0 in units of 10: wiggle ~ 5
  EXPECT_LT(std::exp(h.log_length(0)), 10.0);
  EXPECT_GT(std::exp(h.log_length(1)), 1e-2);         // irrelevant: much longer than its 1e-3 spread
  EXPECT_LT(h.log_length(1), std::log(1e-3) + 20.0);  // ... but the prior keeps it finite
  Eigen::MatrixXd Xt;
  Eigen::VectorXd yt;
  synthetic(200, Xt, yt, 6);
  const Eigen::VectorXd mu = m.predict_mean(Xt);
  EXPECT_LT(std::sqrt((mu - yt).squaredNorm() / 200.0), 0.65);
}

TEST(Fit, ParallelRestartsEqualSerial) {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  synthetic(200, X, y, 7);
  for (Method method : {Method::Exact, Method::Vfe}) {
    GpConfig c;
    c.method = method;
    c.inducing_points = 40;
    c.restarts = 4;
    c.parallel_restarts = true;
    const GpModel a = fit_gp(X, y, c);
    c.parallel_restarts = false;
    const GpModel b = fit_gp(X, y, c);
    EXPECT_EQ(a.hyper_std.pack(), b.hyper_std.pack());
    EXPECT_EQ(a.weights, b.weights);
    EXPECT_EQ(a.objective, b.objective);
  }
}

TEST(Fit, VfeAndSubsetPredictSensibly) {
  Eigen::MatrixXd X, Xt;
  Eigen::VectorXd y, yt;
  synthetic(1500, X, y, 8);
  synthetic(300, Xt, yt, 9);
  for (auto [method, sub] :
       {std::pair{Method::Vfe, SubsetPredict::Subset}, std::pair{Method::SubsetOfData, SubsetPredict::Subset},
        std::pair{Method::SubsetOfData, SubsetPredict::FullVfe}}) {
    GpConfig c;
    c.method = method;
    c.subset_predict = sub;
    c.inducing_points = 30;
    c.subset_size = 300;
    c.restarts = 2;
    const GpModel m = fit_gp(X, y, c);
    Eigen::VectorXd mu, var;
    m.predict(Xt, mu, var);
    const double rmse = std::sqrt((mu - yt).squaredNorm() / 300.0);
    EXPECT_LT(rmse, 0.65) << to_string(method);
    EXPECT_GT(var.minCoeff(), 0.0);
    EXPECT_LT(var.maxCoeff(), 25.0);  // latent variance below the prior sf^2 ~ var(y)
  }
}

TEST(ModelIo, SaveLoadRoundTripPredictsIdentically) {
  Eigen::MatrixXd X, Xt;
  Eigen::VectorXd y, yt;
  synthetic(400, X, y, 10);
  synthetic(50, Xt, yt, 11);
  GpConfig c;
  c.inducing_points = 50;
  c.restarts = 1;
  const GpModel m = fit_gp(X, y, c);
  const auto dir = std::filesystem::temp_directory_path() / "debias_gp_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "model.h5";
  std::filesystem::remove(file);
  {
    debias::io::H5Store store(file, debias::io::H5Store::Mode::kWrite);
    save_model(store, "/models/fold0/z", m);
    save_model(store, "/models/fold0/z", m);  // overwriting an existing group works
    save_model(store, "/models/fold1/z", m);
    store.commit_file();
  }
  const GpModel l = load_model(file, "/models/fold0/z");
  Eigen::VectorXd mu0, v0, mu1, v1;
  m.predict(Xt, mu0, v0);
  l.predict(Xt, mu1, v1);
  EXPECT_EQ(mu0, mu1);
  EXPECT_EQ(v0, v1);
  EXPECT_EQ(l.hyper().pack(), m.hyper().pack());
  EXPECT_EQ(l.method, m.method);
  EXPECT_THROW(load_model(file, "/models/fold9/z"), InputError);
  EXPECT_THROW(load_model(dir / "missing.h5", "/m"), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Fit, BadInputThrows) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(10, 2);
  Eigen::VectorXd y = Eigen::VectorXd::Random(9);
  EXPECT_THROW(fit_gp(X, y, GpConfig{}), InputError);
  GpConfig c;
  c.restarts = 0;
  EXPECT_THROW(fit_gp(X, Eigen::VectorXd::Random(10), c), InputError);
  EXPECT_THROW(method_from_string("fitc"), InputError);
}

}  // namespace
}  // namespace debias::gp
