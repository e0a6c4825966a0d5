#include <gtest/gtest.h>

#include <random>

#include "debias/geometry/se3.hpp"

using namespace debias::geometry;

namespace {
Vec6 random_xi(std::mt19937& rng, double rot_scale, double trans_scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 xi;
  for (int i = 0; i < 3; ++i) xi(i) = trans_scale * n(rng);
  for (int i = 3; i < 6; ++i) xi(i) = rot_scale * n(rng);
  return xi;
}
}  // namespace

TEST(SO3, ExpLogRoundTripIncludingSmallAndNearPi) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double angle : {0.0, 1e-12, 1e-7, 1e-3, 0.5, 2.0, M_PI - 1e-3, M_PI - 1e-6, M_PI - 1e-9}) {
    for (int trial = 0; trial < 20; ++trial) {
      Vec3 axis(u(rng), u(rng), u(rng));
      axis.normalize();
      const Vec3 phi = angle * axis;
      const Mat3 C = so3_exp(phi);
      EXPECT_NEAR((C * C.transpose() - Mat3::Identity()).norm(), 0.0, 1e-12);
      EXPECT_NEAR(C.determinant(), 1.0, 1e-12);
      const Vec3 back = so3_log(C);
      // Rotation equality is what matters near pi (phi and -phi are the same rotation there).
      EXPECT_NEAR((so3_exp(back) - C).norm(), 0.0, 1e-9) << "angle " << angle;
      if (angle < M_PI - 1e-4) {
        EXPECT_NEAR((back - phi).norm(), 0.0, 1e-9) << "angle " << angle;
      }
    }
  }
}

TEST(SE3, ExpLogRoundTrip) {
  std::mt19937 rng(2);
  for (double rs : {1e-9, 1e-4, 0.3, 1.0}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Vec6 xi = random_xi(rng, rs, 2.0);
      if (xi.tail<3>().norm() > M_PI - 1e-3) continue;
      const Mat4 T = se3_exp(xi);
      EXPECT_NEAR((se3_log(T) - xi).norm(), 0.0, 1e-9);
      EXPECT_NEAR((se3_exp(se3_log(T)) - T).norm(), 0.0, 1e-9);
    }
  }
}

TEST(SE3, HatVeeInverseAdjoint) {
  std::mt19937 rng(3);
  const Vec6 xi = random_xi(rng, 0.7, 1.5);
  EXPECT_NEAR((vee(hat(xi)) - xi).norm(), 0.0, 1e-15);
  const Mat4 T = se3_exp(random_xi(rng, 0.9, 3.0));
  EXPECT_NEAR((se3_inverse(T) * T - Mat4::Identity()).norm(), 0.0, 1e-12);
  // T exp(xi^) T^-1 = exp((Ad(T) xi)^)
  const Mat4 lhs = T * se3_exp(xi) * se3_inverse(T);
  const Mat4 rhs = se3_exp(se3_adjoint(T) * xi);
  EXPECT_NEAR((lhs - rhs).norm(), 0.0, 1e-10);
}

TEST(SO3, LeftJacobianMatchesNumericalDerivative) {
  // exp((phi + d)^) ~= exp((J d)^) exp(phi^)  =>  J = d/dd ln(exp((phi+d)^) exp(phi^)^T)
  std::mt19937 rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec3 phi = random_xi(rng, 0.8, 0.0).tail<3>();
    Mat3 numeric;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vec3 d = Vec3::Zero();
      d(i) = h;
      const Vec3 plus = so3_log(so3_exp(phi + d) * so3_exp(phi).transpose());
      const Vec3 minus = so3_log(so3_exp(phi - d) * so3_exp(phi).transpose());
      numeric.col(i) = (plus - minus) / (2 * h);
    }
    EXPECT_NEAR((numeric - so3_left_jacobian(phi)).norm(), 0.0, 1e-7);
    EXPECT_NEAR((so3_left_jacobian(phi) * so3_left_jacobian_inverse(phi) - Mat3::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(SE3, LeftJacobianMatchesNumericalDerivative) {
  std::mt19937 rng(5);
  for (double rs : {1e-7, 0.5}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Vec6 xi = random_xi(rng, rs, 1.0);
      Mat6 numeric;
      const double h = 1e-6;
      for (int i = 0; i < 6; ++i) {
        Vec6 d = Vec6::Zero();
        d(i) = h;
        const Vec6 plus = se3_log(se3_exp(xi + d) * se3_inverse(se3_exp(xi)));
        const Vec6 minus = se3_log(se3_exp(xi - d) * se3_inverse(se3_exp(xi)));
        numeric.col(i) = (plus - minus) / (2 * h);
      }
      EXPECT_NEAR((numeric - se3_left_jacobian(xi)).norm(), 0.0, 1e-6) << "rs " << rs << " xi " << xi.transpose();
      EXPECT_NEAR((se3_left_jacobian(xi) * se3_left_jacobian_inverse(xi) - Mat6::Identity()).norm(), 0.0, 1e-10);
    }
  }
}

TEST(SE3, InterpolationEndpointsAndMidpoint) {
  std::mt19937 rng(6);
  const Mat4 T0 = se3_exp(random_xi(rng, 0.5, 2.0));
  const Vec6 step = random_xi(rng, 0.3, 1.0);
  const Mat4 T1 = se3_exp(step) * T0;
  EXPECT_NEAR((interpolate(T0, T1, 0.0) - T0).norm(), 0.0, 1e-12);
  EXPECT_NEAR((interpolate(T0, T1, 1.0) - T1).norm(), 0.0, 1e-10);
  EXPECT_NEAR((interpolate(T0, T1, 0.5) - se3_exp(0.5 * step) * T0).norm(), 0.0, 1e-10);
}

TEST(SE3, RotationAngleAndOrthonormalize) {
  const Mat4 T = se3_exp((Vec6() << 1, 2, 3, 0.0, 0.0, 0.4).finished());
  EXPECT_NEAR(rotation_angle(T), 0.4, 1e-12);
  Mat4 noisy = T;
  noisy(0, 1) += 1e-4;
  const Mat4 fixed = orthonormalize(noisy);
  const Mat3 C = fixed.topLeftCorner<3, 3>();
  EXPECT_NEAR((C * C.transpose() - Mat3::Identity()).norm(), 0.0, 1e-12);
}

TEST(SE3, AccurateRotationAngleKeepsSmallAnglesThatTheTraceLoses) {
  using namespace debias::geometry;
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  for (double deg : {0.0, 0.01, 1.0, 90.0, 179.0}) {
    const Mat3 C = Eigen::AngleAxisd(deg * M_PI / 180.0, axis).toRotationMatrix();
    EXPECT_NEAR(accurate_rotation_angle(C) * 180.0 / M_PI, deg, 1e-9) << deg;
  }
  // 0.02 degree, with the matrix scaled by 1 + 1e-7 as a 7-digit pose file leaves it: acos of
  // the trace reads 0 (the clamp), the sine and cosine together still 0.02.
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = (1.0 + 1e-7) * Eigen::AngleAxisd(0.02 * M_PI / 180.0, axis).toRotationMatrix();
  EXPECT_NEAR(accurate_rotation_angle(T.topLeftCorner<3, 3>()) * 180.0 / M_PI, 0.02, 1e-5);
  EXPECT_GT(std::abs(rotation_angle(T) * 180.0 / M_PI - 0.02), 0.01);
}
