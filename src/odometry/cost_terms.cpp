#include "debias/odometry/cost_terms.hpp"

#include <Eigen/Cholesky>

namespace debias::odometry {

using namespace geometry;

void GemanMcClure::evaluate(double s, double out[3]) const {
  const double d = c2 + s;
  out[0] = 0.5 * c2 * s / d;
  out[1] = 0.5 * c2 * c2 / (d * d);
  out[2] = -c2 * c2 / (d * d * d);
}

Mat4 pose_at(const Mat4& T, const Vec6& varpi, double t) { return se3_exp(t * varpi) * T; }

Vec3 measurement_error(const Mat4& T, const Vec6& varpi, const Vec3& p, const Vec3& q, double t, bool continuous,
                       Mat3x6* J_eps, Mat3x6* J_varpi) {
  const Mat3 C = T.topLeftCorner<3, 3>();
  const Vec3 r = T.topRightCorner<3, 1>();
  Vec3 pp = p;  // p' = exp(-t varpi^) p: the point in the frame of T_k
  Mat4 M = Mat4::Identity();
  if (continuous) {
    M = se3_exp(-t * varpi);
    pp = M.topLeftCorner<3, 3>() * p + M.topRightCorner<3, 1>();
  }
  // T^-1 p' = C^T (p' - r)
  const Vec3 e = q - C.transpose() * (pp - r);
  if (J_eps == nullptr && J_varpi == nullptr) return e;
  Mat3x6 A;
  A.leftCols<3>() = C.transpose();
  A.rightCols<3>() = -C.transpose() * hat(pp);
  if (J_eps != nullptr) *J_eps = A;
  if (J_varpi != nullptr) {
    if (continuous) {
      *J_varpi = t * A * se3_left_jacobian(-t * varpi);
    } else {
      J_varpi->setZero();
    }
  }
  return e;
}

Mat12 motion_prior_information(double dt, const Vec6& qc_diag) {
  const Mat6 Qinv = qc_diag.cwiseInverse().asDiagonal();
  Mat12 A;
  A.topLeftCorner<6, 6>() = (12.0 / (dt * dt * dt)) * Qinv;
  A.topRightCorner<6, 6>() = (-6.0 / (dt * dt)) * Qinv;
  A.bottomLeftCorner<6, 6>() = (-6.0 / (dt * dt)) * Qinv;
  A.bottomRightCorner<6, 6>() = (4.0 / dt) * Qinv;
  return A;
}

Mat12 whitening(const Mat12& information) {
  const Eigen::LLT<Mat12> llt(information);
  return llt.matrixU();  // A = U^T U
}

Vec12 motion_prior_residual(const Mat4& T1, const Vec6& w1, const Mat4& T2, const Vec6& w2, double dt, const Mat12& W,
                            Mat12x6* J_eps1, Mat12x6* J_w1, Mat12x6* J_eps2, Mat12x6* J_w2) {
  const Mat4 T21 = T2 * se3_inverse(T1);
  const Vec6 xi = se3_log(T21);
  const Mat6 Jinv = se3_left_jacobian_inverse(xi);
  Vec12 e;
  e.head<6>() = xi - dt * w1;
  e.tail<6>() = Jinv * w2 - w1;
  if (J_eps1 != nullptr || J_eps2 != nullptr) {
    // G = d(J^-1(xi) w2)/dxi by central differences: the closed form is a long series and the
    // common approximation 0.5 w2^curly loses accuracy at highway speeds (|rho| ~ 1 m per frame).
    Mat6 G;
    constexpr double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Vec6 d = Vec6::Zero();
      d(i) = h;
      G.col(i) = (se3_left_jacobian_inverse(xi + d) * w2 - se3_left_jacobian_inverse(xi - d) * w2) / (2.0 * h);
    }
    Mat12x6 J;
    if (J_eps1 != nullptr) {
      const Mat6 dxi = -Jinv * se3_adjoint(T21);
      J.topRows<6>() = dxi;
      J.bottomRows<6>() = G * dxi;
      *J_eps1 = W * J;
    }
    if (J_eps2 != nullptr) {
      J.topRows<6>() = Jinv;
      J.bottomRows<6>() = G * Jinv;
      *J_eps2 = W * J;
    }
  }
  if (J_w1 != nullptr) {
    Mat12x6 J;
    J.topRows<6>() = -dt * Mat6::Identity();
    J.bottomRows<6>() = -Mat6::Identity();
    *J_w1 = W * J;
  }
  if (J_w2 != nullptr) {
    Mat12x6 J;
    J.topRows<6>().setZero();
    J.bottomRows<6>() = Jinv;
    *J_w2 = W * J;
  }
  return W * e;
}

Vec12 state_prior_residual(const Mat4& T, const Vec6& w, const Mat4& T_mean, const Vec6& w_mean, const Mat12& W,
                           Mat12x6* J_eps, Mat12x6* J_w) {
  const Vec6 xi = se3_log(T * se3_inverse(T_mean));
  Vec12 e;
  e.head<6>() = xi;
  e.tail<6>() = w - w_mean;
  if (J_eps != nullptr) {
    Mat12x6 J = Mat12x6::Zero();
    J.topRows<6>() = se3_left_jacobian_inverse(xi);
    *J_eps = W * J;
  }
  if (J_w != nullptr) {
    Mat12x6 J = Mat12x6::Zero();
    J.bottomRows<6>() = Mat6::Identity();
    *J_w = W * J;
  }
  return W * e;
}

}  // namespace debias::odometry
