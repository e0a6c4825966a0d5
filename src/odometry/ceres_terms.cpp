#include "ceres_terms.hpp"

namespace debias::odometry {

using namespace geometry;
namespace {

// Writes a k x 6 tangent Jacobian into a k x 12 ambient block (see the header's convention).
template <int K>
void write_pose_jacobian(const Eigen::Matrix<double, K, 6>& J, double* out) {
  Eigen::Map<Eigen::Matrix<double, K, 12, Eigen::RowMajor>> A(out);
  A.template leftCols<6>() = J;
  A.template rightCols<6>().setZero();
}
template <int K>
void write_velocity_jacobian(const Eigen::Matrix<double, K, 6>& J, double* out) {
  Eigen::Map<Eigen::Matrix<double, K, 6, Eigen::RowMajor>> A(out);
  A = J;
}

}  // namespace

void GemanMcClureLoss::Evaluate(double s, double out[3]) const {
  gm_.evaluate(s, out);
  out[0] *= 2.0;
  out[1] *= 2.0;
  out[2] *= 2.0;
}

Mat4 pose_from_params(const double* x) {
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = Eigen::Map<const Mat3>(x);
  T.topRightCorner<3, 1>() = Eigen::Map<const Vec3>(x + 9);
  return T;
}

void pose_to_params(const Mat4& T, double* x) {
  Eigen::Map<Mat3> C(x);
  Eigen::Map<Vec3> r(x + 9);
  C = T.topLeftCorner<3, 3>();
  r = T.topRightCorner<3, 1>();
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Vec6 d = Eigen::Map<const Vec6>(delta);
  pose_to_params(se3_exp(d) * pose_from_params(x), x_plus_delta);
  return true;
}

bool PoseManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<6>().setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<Vec6> d(y_minus_x);
  d = se3_log(pose_from_params(y) * se3_inverse(pose_from_params(x)));
  return true;
}

bool PoseManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 12, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<6>().setIdentity();
  return true;
}

PointToPlaneCost::PointToPlaneCost(const Vec3& p, const Vec3& q, const Vec3& n, double t, bool continuous, double sigma)
    : p_(p), q_(q), n_(n / sigma), t_(t), continuous_(continuous) {}

bool PointToPlaneCost::Evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const Mat4 T = pose_from_params(parameters[0]);
  const Vec6 w = Eigen::Map<const Vec6>(parameters[1]);
  Mat3x6 Je, Jw;
  const bool want = jacobians != nullptr;
  const Vec3 e = measurement_error(T, w, p_, q_, t_, continuous_, want ? &Je : nullptr, want ? &Jw : nullptr);
  residuals[0] = n_.dot(e);
  if (want) {
    if (jacobians[0] != nullptr) write_pose_jacobian<1>(n_.transpose() * Je, jacobians[0]);
    if (jacobians[1] != nullptr) write_velocity_jacobian<1>(n_.transpose() * Jw, jacobians[1]);
  }
  return true;
}

PointToPointCost::PointToPointCost(const Vec3& p, const Vec3& q, double t, bool continuous, double sigma)
    : p_(p), q_(q), t_(t), continuous_(continuous), inv_sigma_(1.0 / sigma) {}

bool PointToPointCost::Evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const Mat4 T = pose_from_params(parameters[0]);
  const Vec6 w = Eigen::Map<const Vec6>(parameters[1]);
  Mat3x6 Je, Jw;
  const bool want = jacobians != nullptr;
  const Vec3 e = measurement_error(T, w, p_, q_, t_, continuous_, want ? &Je : nullptr, want ? &Jw : nullptr);
  Eigen::Map<Vec3> res(residuals);
  res = inv_sigma_ * e;
  if (want) {
    if (jacobians[0] != nullptr) write_pose_jacobian<3>(Mat3x6(inv_sigma_ * Je), jacobians[0]);
    if (jacobians[1] != nullptr) write_velocity_jacobian<3>(Mat3x6(inv_sigma_ * Jw), jacobians[1]);
  }
  return true;
}

bool MotionPriorCost::Evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const Mat4 T1 = pose_from_params(parameters[0]);
  const Vec6 w1 = Eigen::Map<const Vec6>(parameters[1]);
  const Mat4 T2 = pose_from_params(parameters[2]);
  const Vec6 w2 = Eigen::Map<const Vec6>(parameters[3]);
  Mat12x6 J[4];
  const auto want = [&](int i) { return jacobians != nullptr && jacobians[i] != nullptr; };
  Eigen::Map<Vec12> res(residuals);
  res = motion_prior_residual(T1, w1, T2, w2, dt_, W_, want(0) ? &J[0] : nullptr, want(1) ? &J[1] : nullptr,
                              want(2) ? &J[2] : nullptr, want(3) ? &J[3] : nullptr);
  if (want(0)) write_pose_jacobian<12>(J[0], jacobians[0]);
  if (want(1)) write_velocity_jacobian<12>(J[1], jacobians[1]);
  if (want(2)) write_pose_jacobian<12>(J[2], jacobians[2]);
  if (want(3)) write_velocity_jacobian<12>(J[3], jacobians[3]);
  return true;
}

bool StatePriorCost::Evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const Mat4 T = pose_from_params(parameters[0]);
  const Vec6 w = Eigen::Map<const Vec6>(parameters[1]);
  Mat12x6 Je, Jw;
  const auto want = [&](int i) { return jacobians != nullptr && jacobians[i] != nullptr; };
  Eigen::Map<Vec12> res(residuals);
  res = state_prior_residual(T, w, T_mean_, w_mean_, W_, want(0) ? &Je : nullptr, want(1) ? &Jw : nullptr);
  if (want(0)) write_pose_jacobian<12>(Je, jacobians[0]);
  if (want(1)) write_velocity_jacobian<12>(Jw, jacobians[1]);
  return true;
}

}  // namespace debias::odometry
