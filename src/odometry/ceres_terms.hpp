#pragma once
// Ceres wrappers of the cost terms in cost_terms.hpp (the same numbers, analytic Jacobians).
//
// Parameter blocks: a pose T = T_{k,0} is 12 doubles [C column-major (9), r (3)] on PoseManifold
// (tangent 6, Plus(T, eps) = exp(eps^) T); a velocity is a plain 6-vector.
//
// Jacobian convention: Ceres multiplies a cost's ambient Jacobian (k x 12) by the manifold's
// PlusJacobian (12 x 6). PoseManifold::PlusJacobian is [I_6; 0], and the pose costs write their
// Jacobian w.r.t. the left perturbation eps into the first 6 columns and zeros into the rest, so
// the product Ceres uses is exactly d r / d eps. (The ambient Jacobian itself is therefore not the
// true derivative w.r.t. the 12 numbers; only use these costs together with PoseManifold.)
#include <ceres/ceres.h>

#include "debias/odometry/cost_terms.hpp"

namespace debias::odometry {

/// The Geman-McClure loss of cost_terms.hpp (rho(s) = 0.5 c^2 s / (c^2 + s)) as a Ceres loss.
/// Ceres' convention is cost = 0.5 * rho_ceres(|f|^2); we return 2 rho so that the total cost
/// Ceres reports equals sum rho(u^2) exactly (the paper's cost).
class GemanMcClureLoss final : public ceres::LossFunction {
 public:
  explicit GemanMcClureLoss(double scale) : gm_(scale) {}
  void Evaluate(double s, double out[3]) const override;

 private:
  GemanMcClure gm_;
};

/// SE(3) on 12 ambient numbers, left perturbation (see the file comment).
class PoseManifold final : public ceres::Manifold {
 public:
  [[nodiscard]] int AmbientSize() const override { return 12; }
  [[nodiscard]] int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// 12 ambient numbers <-> 4x4 pose.
Mat4 pose_from_params(const double* x);
void pose_to_params(const Mat4& T, double* x);

/// Point-to-plane: r = n^T e / sigma (1 residual); blocks (pose, velocity).
class PointToPlaneCost final : public ceres::SizedCostFunction<1, 12, 6> {
 public:
  PointToPlaneCost(const Vec3& p, const Vec3& q, const Vec3& n, double t, bool continuous, double sigma);
  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Vec3 p_, q_, n_;
  double t_;
  bool continuous_;
};

/// Point-to-point: r = e / sigma (3 residuals, R = sigma^2 I); blocks (pose, velocity).
class PointToPointCost final : public ceres::SizedCostFunction<3, 12, 6> {
 public:
  PointToPointCost(const Vec3& p, const Vec3& q, double t, bool continuous, double sigma);
  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Vec3 p_, q_;
  double t_;
  bool continuous_;
  double inv_sigma_;
};

/// Constant-velocity motion prior; blocks (pose_1, velocity_1, pose_2, velocity_2).
class MotionPriorCost final : public ceres::SizedCostFunction<12, 12, 6, 12, 6> {
 public:
  MotionPriorCost(double dt, const Mat12& W) : dt_(dt), W_(W) {}
  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double dt_;
  Mat12 W_;
};

/// Gaussian prior on one state (the marginal of the previous frame); blocks (pose, velocity).
class StatePriorCost final : public ceres::SizedCostFunction<12, 12, 6> {
 public:
  StatePriorCost(const Mat4& T_mean, const Vec6& w_mean, const Mat12& W) : T_mean_(T_mean), w_mean_(w_mean), W_(W) {}
  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Mat4 T_mean_;
  Vec6 w_mean_;
  Mat12 W_;
};

}  // namespace debias::odometry
