#pragma once
// The cost terms of the odometry (paper, "Trajectory Estimation"), in plain Eigen so both the
// hand-written Gauss-Newton and the Ceres problem evaluate exactly the same numbers.
//
// State convention (STEAM, Anderson & Barfoot 2015): a frame's state is x_k = (T_k, varpi_k) with
// T_k = T_{k,0} (world -> sensor, the inverse of the pipeline's T_w_s) and the body-centric
// velocity varpi_k = [nu; omega] in R^6, dT/dt = varpi^ T. Perturbations: T <- exp(eps^) T (left,
// eps = [rho; phi]), varpi <- varpi + delta.
//
// Measurement (a keypoint p of frame k at time t relative to the frame stamp, matched to the map
// point q in the world):  e = q - T(t)^-1 p   (the paper's e_j = q - T_{0,k} p), with
//   T(t) = exp(t varpi_k^) T_k   in continuous time (constant body velocity), T(t) = T_k otherwise.
//   point-to-plane:  u^2 = e^T n n^T e / sigma_plane^2            (paper eq. point-to-plane)
//   point-to-point:  u^2 = e^T R^-1 e,  R = sigma_point^2 I        (paper eq. point-to-point)
// Each term costs rho(u^2) with the Geman-McClure rho below.
//
// Motion prior between consecutive states (white-noise-on-acceleration, STEAM eq. (25)):
//   xi_21 = ln(T_2 T_1^-1)^vee,
//   e = [ xi_21 - dt varpi_1 ;  J^-1(xi_21) varpi_2 - varpi_1 ],   cost 0.5 e^T Q(dt)^-1 e,
//   Q(dt) = [dt^3/3 Qc, dt^2/2 Qc; dt^2/2 Qc, dt Qc],  Qc = diag(power spectral density).
#include <Eigen/Core>

#include "debias/geometry/se3.hpp"

namespace debias::odometry {

using geometry::Mat3;
using geometry::Mat4;
using geometry::Mat6;
using geometry::Vec3;
using geometry::Vec6;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat12x6 = Eigen::Matrix<double, 12, 6>;
using Mat3x6 = Eigen::Matrix<double, 3, 6>;

/// Geman-McClure on the squared whitened norm s = u^2 with scale c > 0:
///   rho(s)   = 0.5 c^2 s / (c^2 + s)        (= 0.5 u^2 / (1 + u^2), the paper's form, at c = 1)
///   rho'(s)  = 0.5 c^4 / (c^2 + s)^2
///   rho''(s) = -c^4 / (c^2 + s)^3
/// Near s = 0 it is the least-squares 0.5 s; it saturates at 0.5 c^2 for outliers.
struct GemanMcClure {
  double c2 = 1.0;  ///< c^2
  explicit GemanMcClure(double scale) : c2(scale * scale) {}
  /// out = {rho, rho', rho''} at s, in the layout of ceres::LossFunction::Evaluate.
  void evaluate(double s, double out[3]) const;
  [[nodiscard]] double rho(double s) const { return 0.5 * c2 * s / (c2 + s); }
  /// IRLS weight 2 rho'(s) = c^4 / (c^2 + s)^2: sum rho(r_i^2) has gradient sum 2 rho' J^T r,
  /// so Gauss-Newton on the weighted squares uses this weight (1 at s = 0).
  [[nodiscard]] double weight(double s) const { return c2 * c2 / ((c2 + s) * (c2 + s)); }
};

/// e = q - T(t)^-1 p and its Jacobians w.r.t. eps (pose) and delta (velocity). With
/// continuous = false, T(t) = T and J_varpi is zero. Either Jacobian pointer may be null.
///   de/deps   = C^T [I, -p'^],                p' = exp(-t varpi^) p,  C the rotation of T
///   de/ddelta = t C^T [I, -p'^] J(-t varpi)  (J the left Jacobian of SE(3))
Vec3 measurement_error(const Mat4& T, const Vec6& varpi, const Vec3& p, const Vec3& q, double t, bool continuous,
                       Mat3x6* J_eps, Mat3x6* J_varpi);

/// Q(dt)^-1 for the white-noise-on-acceleration prior (see the file comment), closed form:
/// [12/dt^3 Qc^-1, -6/dt^2 Qc^-1; -6/dt^2 Qc^-1, 4/dt Qc^-1].
Mat12 motion_prior_information(double dt, const Vec6& qc_diag);
/// Upper-triangular W with W^T W = A (A symmetric positive definite): whitened r = W e.
Mat12 whitening(const Mat12& information);

/// Whitened motion-prior residual r = W e (W = whitening(Q(dt)^-1)) and its Jacobians w.r.t.
/// (eps_1, delta_1, eps_2, delta_2); any Jacobian pointer may be null. Exact to first order: the
/// derivative of J^-1(xi) varpi_2 w.r.t. xi is taken by central differences (6x6, once per call),
/// everything else is closed form:
///   dxi/deps_1 = -J^-1(xi) Ad(T_2 T_1^-1),  dxi/deps_2 = J^-1(xi).
Vec12 motion_prior_residual(const Mat4& T1, const Vec6& w1, const Mat4& T2, const Vec6& w2, double dt, const Mat12& W,
                            Mat12x6* J_eps1, Mat12x6* J_w1, Mat12x6* J_eps2, Mat12x6* J_w2);

/// Whitened Gaussian prior on one state around (T_mean, w_mean): r = W [ln(T T_mean^-1)^vee;
/// w - w_mean]; used for the marginal of the previous frame in the sliding window.
/// J_eps = W [J^-1(xi); 0], J_w = W [0; I].
Vec12 state_prior_residual(const Mat4& T, const Vec6& w, const Mat4& T_mean, const Vec6& w_mean, const Mat12& W,
                           Mat12x6* J_eps, Mat12x6* J_w);

/// T(t) = exp(t varpi^) T: the pose of a point at time t (relative to the frame stamp).
Mat4 pose_at(const Mat4& T, const Vec6& varpi, double t);

}  // namespace debias::odometry
