// Cost terms and their Jacobians against central differences on the manifold; the
// Geman-McClure loss against its formula; the Ceres wrappers against the Eigen terms.
#include <gtest/gtest.h>

#include "ceres_terms.hpp"
#include "debias/odometry/cost_terms.hpp"

namespace debias::odometry {
namespace {

using namespace geometry;

Mat4 random_pose(int seed, double trans = 2.0, double rot = 0.5) {
  std::srand(static_cast<unsigned>(seed));
  Vec6 xi = Vec6::Random();
  xi.head<3>() *= trans;
  xi.tail<3>() *= rot;
  return se3_exp(xi);
}

// Numerical Jacobian of f w.r.t. a left perturbation of T (tangent 6).
template <int N, typename F>
Eigen::Matrix<double, N, 6> numeric_pose(const F& f, const Mat4& T) {
  Eigen::Matrix<double, N, 6> J;
  constexpr double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vec6 d = Vec6::Zero();
    d(i) = h;
    J.col(i) = (f(Mat4(se3_exp(d) * T)) - f(Mat4(se3_exp(-d) * T))) / (2 * h);
  }
  return J;
}
template <int N, typename F>
Eigen::Matrix<double, N, 6> numeric_vec(const F& f, const Vec6& w) {
  Eigen::Matrix<double, N, 6> J;
  constexpr double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vec6 d = Vec6::Zero();
    d(i) = h;
    J.col(i) = (f(Vec6(w + d)) - f(Vec6(w - d))) / (2 * h);
  }
  return J;
}

TEST(GemanMcClure, MatchesFormulaAndDerivatives) {
  for (double c : {0.1, 1.0, 3.0}) {
    const GemanMcClure gm(c);
    for (double u : {0.0, 0.05, 0.3, 1.0, 4.0}) {
      const double s = u * u;
      double out[3];
      gm.evaluate(s, out);
      const double c2 = c * c;
      EXPECT_NEAR(out[0], 0.5 * (s / c2) / (1.0 + s / c2) * c2, 1e-14);
      if (c == 1.0) {
        EXPECT_NEAR(out[0], 0.5 * u * u / (1.0 + u * u), 1e-14);  // the paper's rho(u)
      }
      const double h = 1e-7 * c2;  // the curvature scale is c^2
      const double lo = std::max(0.0, s - h), hi = s + h;
      double a[3], b[3];
      gm.evaluate(lo, a);
      gm.evaluate(hi, b);
      EXPECT_NEAR(out[1], (b[0] - a[0]) / (hi - lo), 1e-6 * (1.0 + out[1]));
      EXPECT_NEAR(out[2], (b[1] - a[1]) / (hi - lo), 1e-5 * (1.0 + std::abs(out[2])));
      EXPECT_NEAR(out[1], 0.5 * c2 * c2 / ((c2 + s) * (c2 + s)), 1e-14);
      EXPECT_NEAR(out[2], -c2 * c2 / ((c2 + s) * (c2 + s) * (c2 + s)), 1e-14);
      EXPECT_NEAR(gm.weight(s), 2.0 * out[1], 1e-14);
    }
  }
  double small[3];
  GemanMcClure(1.0).evaluate(1e-10, small);
  EXPECT_NEAR(small[1], 0.5, 1e-9);  // least squares near zero
  GemanMcClureLoss loss(0.5);
  double ceres_out[3], ours[3];
  loss.Evaluate(0.7, ceres_out);
  GemanMcClure(0.5).evaluate(0.7, ours);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(ceres_out[i], 2.0 * ours[i]);  // Ceres halves
}

TEST(MeasurementError, JacobiansMatchNumerical) {
  const Vec3 p(10.0, -3.0, 1.0), q(4.0, 2.0, -1.0);
  for (int seed = 1; seed <= 5; ++seed) {
    const Mat4 T = random_pose(seed);
    Vec6 w;
    w << -10.0, 0.5, 0.1, 0.02, -0.05, 0.3;
    for (bool continuous : {false, true}) {
      const double t = -0.07;
      Mat3x6 Je, Jw;
      const Vec3 e = measurement_error(T, w, p, q, t, continuous, &Je, &Jw);
      const Mat4 Tt = continuous ? pose_at(T, w, t) : T;
      EXPECT_TRUE(e.isApprox(q - (se3_inverse(Tt) * p.homogeneous()).head<3>(), 1e-12));
      const auto fe = [&](const Mat4& X) { return measurement_error(X, w, p, q, t, continuous, nullptr, nullptr); };
      const auto fw = [&](const Vec6& X) { return measurement_error(T, X, p, q, t, continuous, nullptr, nullptr); };
      EXPECT_LT((Je - numeric_pose<3>(fe, T)).norm(), 1e-6) << seed;
      EXPECT_LT((Jw - numeric_vec<3>(fw, w)).norm(), 1e-6) << seed;
    }
  }
}

TEST(MotionPrior, JacobiansMatchNumerical) {
  const Vec6 qc = (Vec6() << 1.0, 1.0, 1.0, 0.1, 0.1, 0.1).finished();
  const double dt = 0.1;
  const Mat12 W = whitening(motion_prior_information(dt, qc));
  EXPECT_TRUE((W.transpose() * W).isApprox(motion_prior_information(dt, qc), 1e-9));
  // Q(dt)^-1 really is the inverse of Q(dt).
  Mat12 Q;
  const Mat6 Qc = qc.asDiagonal();
  Q << dt * dt * dt / 3 * Qc, dt * dt / 2 * Qc, dt * dt / 2 * Qc, dt * Qc;
  EXPECT_TRUE((Q * motion_prior_information(dt, qc)).isApprox(Mat12::Identity(), 1e-9));

  Vec6 w1, w2;
  w1 << -12.0, 0.3, 0.1, 0.01, 0.02, -0.2;
  w2 << -11.0, 0.2, -0.1, 0.03, 0.0, -0.25;
  const Mat4 T1 = random_pose(7);
  const Mat4 T2 = se3_exp(dt * w1 + 0.05 * Vec6::Random()) * T1;
  Mat12x6 J1, J2, J3, J4;
  const Vec12 r = motion_prior_residual(T1, w1, T2, w2, dt, W, &J1, &J2, &J3, &J4);
  // Exact motion gives zero error.
  EXPECT_LT(
      motion_prior_residual(T1, w1, Mat4(se3_exp(dt * w1) * T1), w1, dt, W, nullptr, nullptr, nullptr, nullptr).norm(),
      1e-8);
  EXPECT_GT(r.norm(), 0.0);
  const auto f1 = [&](const Mat4& X) {
    return motion_prior_residual(X, w1, T2, w2, dt, W, nullptr, nullptr, nullptr, nullptr);
  };
  const auto f2 = [&](const Vec6& X) {
    return motion_prior_residual(T1, X, T2, w2, dt, W, nullptr, nullptr, nullptr, nullptr);
  };
  const auto f3 = [&](const Mat4& X) {
    return motion_prior_residual(T1, w1, X, w2, dt, W, nullptr, nullptr, nullptr, nullptr);
  };
  const auto f4 = [&](const Vec6& X) {
    return motion_prior_residual(T1, w1, T2, X, dt, W, nullptr, nullptr, nullptr, nullptr);
  };
  const auto check = [](const Mat12x6& a, const Mat12x6& n) { EXPECT_LT((a - n).norm(), 1e-5 * (1.0 + n.norm())); };
  check(J1, numeric_pose<12>(f1, T1));
  check(J2, numeric_vec<12>(f2, w1));
  check(J3, numeric_pose<12>(f3, T2));
  check(J4, numeric_vec<12>(f4, w2));
}

TEST(StatePrior, JacobiansMatchNumerical) {
  const Mat4 Tm = random_pose(3);
  const Mat4 T = se3_exp(0.1 * Vec6::Random()) * Tm;
  const Vec6 wm = Vec6::Random(), w = Vec6::Random();
  Mat12 A = Mat12::Random();
  A = A * A.transpose() + Mat12::Identity();
  const Mat12 W = whitening(A);
  Mat12x6 Je, Jw;
  state_prior_residual(T, w, Tm, wm, W, &Je, &Jw);
  const auto fe = [&](const Mat4& X) { return state_prior_residual(X, w, Tm, wm, W, nullptr, nullptr); };
  const auto fw = [&](const Vec6& X) { return state_prior_residual(T, X, Tm, wm, W, nullptr, nullptr); };
  EXPECT_LT((Je - numeric_pose<12>(fe, T)).norm(), 1e-5);
  EXPECT_LT((Jw - numeric_vec<12>(fw, w)).norm(), 1e-5);
}

TEST(CeresTerms, MatchTheEigenTermsThroughTheManifold) {
  const Mat4 T = random_pose(11);
  Vec6 w;
  w << -8.0, 0.1, 0.0, 0.0, 0.01, 0.2;
  const Vec3 p(5, 1, -1), q(-2, 3, 0.5), n = Vec3(1, 2, 2).normalized();
  const double t = -0.03, sigma = 0.2;
  double x[12];
  pose_to_params(T, x);
  const double* params[2] = {x, w.data()};
  PoseManifold manifold;
  Eigen::Matrix<double, 12, 6, Eigen::RowMajor> plus_jac;
  manifold.PlusJacobian(x, plus_jac.data());

  PointToPlaneCost plane(p, q, n, t, true, sigma);
  double r = 0.0;
  Eigen::Matrix<double, 1, 12, Eigen::RowMajor> Ja;
  Eigen::Matrix<double, 1, 6, Eigen::RowMajor> Jv;
  double* jac[2] = {Ja.data(), Jv.data()};
  ASSERT_TRUE(plane.Evaluate(params, &r, jac));
  Mat3x6 Je, Jw;
  const Vec3 e = measurement_error(T, w, p, q, t, true, &Je, &Jw);
  EXPECT_NEAR(r, n.dot(e) / sigma, 1e-12);
  EXPECT_LT((Ja * plus_jac - n.transpose() * Je / sigma).norm(), 1e-12);
  EXPECT_LT((Jv - n.transpose() * Jw / sigma).norm(), 1e-12);

  // Manifold Plus / Minus round trip.
  Vec6 d;
  d << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03;
  double y[12];
  manifold.Plus(x, d.data(), y);
  Vec6 back;
  manifold.Minus(y, x, back.data());
  EXPECT_TRUE(back.isApprox(d, 1e-10));
}

}  // namespace
}  // namespace debias::odometry
