#include "debias/geometry/se3.hpp"

#include <algorithm>
#include <cmath>

namespace debias::geometry {
namespace {
// Below this angle the trigonometric coefficients are evaluated by their Taylor series:
// forms like (a - sin a) / a^3 lose all precision to cancellation long before a reaches 0.
constexpr double kSeriesAngle = 1e-2;

// (1 - cos a) / a^2 without cancellation.
double coeff_one_minus_cos(double a) {
  if (a < 1e-12) return 0.5;
  const double s = std::sin(0.5 * a) / (0.5 * a);
  return 0.5 * s * s;
}
// (a - sin a) / a^3.
double coeff_a_minus_sin(double a) {
  const double a2 = a * a;
  if (a < kSeriesAngle) return 1.0 / 6.0 - a2 / 120.0 + a2 * a2 / 5040.0;
  return (a - std::sin(a)) / (a2 * a);
}
}  // namespace

Mat3 hat(const Vec3& p) {
  Mat3 m;
  m << 0.0, -p.z(), p.y(), p.z(), 0.0, -p.x(), -p.y(), p.x(), 0.0;
  return m;
}

Vec3 vee(const Mat3& m) { return Vec3(m(2, 1), m(0, 2), m(1, 0)); }

Mat4 hat(const Vec6& xi) {
  Mat4 m = Mat4::Zero();
  m.topLeftCorner<3, 3>() = hat(Vec3(xi.tail<3>()));
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

Vec6 vee(const Mat4& m) {
  Vec6 xi;
  xi.head<3>() = m.topRightCorner<3, 1>();
  xi.tail<3>() = vee(Mat3(m.topLeftCorner<3, 3>()));
  return xi;
}

Mat3 so3_exp(const Vec3& phi) {
  const double angle = phi.norm();
  const Mat3 W = hat(phi);
  const double sinc = angle < 1e-12 ? 1.0 : std::sin(angle) / angle;
  return Mat3::Identity() + sinc * W + coeff_one_minus_cos(angle) * W * W;
}

Vec3 so3_log(const Mat3& C) {
  // The angle from atan2(sin, cos) stays accurate near 0 and near pi, where acos does not.
  const Vec3 w(C(2, 1) - C(1, 2), C(0, 2) - C(2, 0), C(1, 0) - C(0, 1));  // 2 sin(angle) axis
  const double sin_angle = 0.5 * w.norm();
  const double cos_angle = 0.5 * (C.trace() - 1.0);
  const double angle = std::atan2(sin_angle, cos_angle);
  if (angle < 1e-6) return 0.5 * w;  // C ~= I + phi^ to first order
  if (cos_angle > -0.5) return (angle / (2.0 * std::sin(angle))) * w;
  // Past 120 degrees the antisymmetric part loses precision; take the axis from the
  // symmetric part instead: (C + C^T)/2 = cos(angle) I + (1 - cos(angle)) a a^T.
  const Mat3 aaT = (0.5 * (C + C.transpose()) - cos_angle * Mat3::Identity()) / (1.0 - cos_angle);
  int k = 0;
  aaT.diagonal().maxCoeff(&k);
  Vec3 axis = aaT.col(k) / std::sqrt(std::max(aaT(k, k), 1e-300));
  axis.normalize();
  if (w.dot(axis) < 0.0) axis = -axis;
  return angle * axis;
}

Mat3 so3_left_jacobian(const Vec3& phi) {
  const double a = phi.norm();
  const Mat3 W = hat(phi);
  return Mat3::Identity() + coeff_one_minus_cos(a) * W + coeff_a_minus_sin(a) * W * W;
}

Mat3 so3_left_jacobian_inverse(const Vec3& phi) {
  const double a = phi.norm();
  const Mat3 W = hat(phi);
  double c;
  if (a < kSeriesAngle) {
    const double a2 = a * a;
    c = 1.0 / 12.0 + a2 / 720.0 + a2 * a2 / 30240.0;
  } else {
    const double half = 0.5 * a;
    c = (1.0 - half * std::cos(half) / std::sin(half)) / (a * a);
  }
  return Mat3::Identity() - 0.5 * W + c * W * W;
}

Mat4 se3_exp(const Vec6& xi) {
  const Vec3 rho = xi.head<3>(), phi = xi.tail<3>();
  return make_pose(so3_exp(phi), so3_left_jacobian(phi) * rho);
}

Vec6 se3_log(const Mat4& T) {
  const Vec3 phi = so3_log(T.topLeftCorner<3, 3>());
  Vec6 xi;
  xi.head<3>() = so3_left_jacobian_inverse(phi) * T.topRightCorner<3, 1>();
  xi.tail<3>() = phi;
  return xi;
}

Mat4 se3_inverse(const Mat4& T) {
  const Mat3 Ct = T.topLeftCorner<3, 3>().transpose();
  return make_pose(Ct, -Ct * T.topRightCorner<3, 1>());
}

Mat6 se3_adjoint(const Mat4& T) {
  const Mat3 C = T.topLeftCorner<3, 3>();
  const Vec3 r = T.topRightCorner<3, 1>();
  Mat6 A = Mat6::Zero();
  A.topLeftCorner<3, 3>() = C;
  A.topRightCorner<3, 3>() = hat(r) * C;
  A.bottomRightCorner<3, 3>() = C;
  return A;
}

namespace {
// The Q block of the SE(3) left Jacobian (Barfoot eq. 7.86).
Mat3 se3_q(const Vec6& xi) {
  const Vec3 rho = xi.head<3>(), phi = xi.tail<3>();
  const Mat3 R = hat(rho), P = hat(phi);
  const double a = phi.norm();
  const double a2 = a * a;
  const double c1 = coeff_a_minus_sin(a);
  double c2, c3;
  if (a < kSeriesAngle) {
    c2 = 1.0 / 24.0 - a2 / 720.0 + a2 * a2 / 40320.0;
    c3 = 1.0 / 120.0 - a2 / 2520.0 + a2 * a2 / 120960.0;
  } else {
    const double a4 = a2 * a2, a5 = a4 * a;
    const double s = std::sin(a), c = std::cos(a);
    c2 = (a2 + 2.0 * c - 2.0) / (2.0 * a4);
    c3 = (2.0 * a - 3.0 * s + a * c) / (2.0 * a5);
  }
  return 0.5 * R + c1 * (P * R + R * P + P * R * P) + c2 * (P * P * R + R * P * P - 3.0 * P * R * P) +
         c3 * (P * R * P * P + P * P * R * P);
}
}  // namespace

Mat6 se3_left_jacobian(const Vec6& xi) {
  const Mat3 J = so3_left_jacobian(xi.tail<3>());
  Mat6 out = Mat6::Zero();
  out.topLeftCorner<3, 3>() = J;
  out.bottomRightCorner<3, 3>() = J;
  out.topRightCorner<3, 3>() = se3_q(xi);
  return out;
}

Mat6 se3_left_jacobian_inverse(const Vec6& xi) {
  const Mat3 Ji = so3_left_jacobian_inverse(xi.tail<3>());
  Mat6 out = Mat6::Zero();
  out.topLeftCorner<3, 3>() = Ji;
  out.bottomRightCorner<3, 3>() = Ji;
  out.topRightCorner<3, 3>() = -Ji * se3_q(xi) * Ji;
  return out;
}

Mat4 interpolate(const Mat4& T0, const Mat4& T1, double alpha) {
  const Vec6 xi = se3_log(T1 * se3_inverse(T0));
  return se3_exp(alpha * xi) * T0;
}

Mat4 make_pose(const Mat3& C, const Vec3& r) {
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = C;
  T.topRightCorner<3, 1>() = r;
  return T;
}

Mat4 orthonormalize(const Mat4& T) {
  Eigen::JacobiSVD<Mat3> svd(T.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 C = svd.matrixU() * svd.matrixV().transpose();
  if (C.determinant() < 0) {
    Mat3 U = svd.matrixU();
    U.col(2) *= -1.0;
    C = U * svd.matrixV().transpose();
  }
  return make_pose(C, T.topRightCorner<3, 1>());
}

double rotation_angle(const Mat4& T) {
  // As the KITTI devkit: d = 0.5 (trace(C) - 1), clamped to [-1, 1].
  const double d = 0.5 * (T(0, 0) + T(1, 1) + T(2, 2) - 1.0);
  return std::acos(std::max(std::min(d, 1.0), -1.0));
}

double accurate_rotation_angle(const Mat3& C) {
  const Vec3 s(C(2, 1) - C(1, 2), C(0, 2) - C(2, 0), C(1, 0) - C(0, 1));
  return std::atan2(0.5 * s.norm(), 0.5 * (C.trace() - 1.0));
}

}  // namespace debias::geometry
