#pragma once
// SE(3) and SO(3) on plain Eigen matrices, following Barfoot, "State Estimation for Robotics"
// (2017): xi = [rho; phi] (translation first), T = exp(xi^) with exp(xi^) = [C, J rho; 0, 1],
// C = exp(phi^), J the left Jacobian of SO(3). Doubles throughout.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace debias::geometry {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
/// A sequence of poses T_w_s(k), one per frame (maps points of frame k into the world).
using Trajectory = std::vector<Mat4>;

/// phi^ : the 3x3 skew-symmetric matrix with phi^ v = phi x v.
Mat3 hat(const Vec3& phi);
/// Inverse of hat for a skew-symmetric matrix.
Vec3 vee(const Mat3& phi_hat);
/// xi^ : the 4x4 member of se(3) for xi = [rho; phi].
Mat4 hat(const Vec6& xi);
/// Inverse of the se(3) hat.
Vec6 vee(const Mat4& xi_hat);

/// C = exp(phi^) (Rodrigues), exact near phi = 0.
Mat3 so3_exp(const Vec3& phi);
/// phi = ln(C)^vee, with |phi| in [0, pi]; stable near 0 and near pi.
Vec3 so3_log(const Mat3& C);
/// Left Jacobian J(phi) of SO(3).
Mat3 so3_left_jacobian(const Vec3& phi);
/// Inverse of the left Jacobian of SO(3).
Mat3 so3_left_jacobian_inverse(const Vec3& phi);

/// T = exp(xi^).
Mat4 se3_exp(const Vec6& xi);
/// xi = ln(T)^vee.
Vec6 se3_log(const Mat4& T);
/// Inverse of a rigid transform, [C^T, -C^T r; 0, 1].
Mat4 se3_inverse(const Mat4& T);
/// Adjoint Ad(T) = [C, r^ C; 0, C], so that T exp(xi^) T^-1 = exp((Ad(T) xi)^).
Mat6 se3_adjoint(const Mat4& T);
/// Left Jacobian of SE(3) (Barfoot eq. 7.85), exp((xi + d)^) ~= exp((J d)^) exp(xi^).
Mat6 se3_left_jacobian(const Vec6& xi);
/// Inverse of the left Jacobian of SE(3).
Mat6 se3_left_jacobian_inverse(const Vec6& xi);

/// Geodesic interpolation: T(alpha) = exp(alpha ln(T1 T0^-1)^) T0, alpha in [0, 1].
Mat4 interpolate(const Mat4& T0, const Mat4& T1, double alpha);

/// Builds a pose from rotation and translation.
Mat4 make_pose(const Mat3& C, const Vec3& r);
/// Projects the rotation block of T back onto SO(3) (removes numerical drift).
Mat4 orthonormalize(const Mat4& T);
/// Rotation angle of the rotation block of T, in radians, as the devkit computes it.
double rotation_angle(const Mat4& T);
/// Rotation angle of C in radians from sine (skew part) and cosine (trace) together. acos of the
/// trace alone, as the devkit does, loses angles of a few 0.01 degree when C is orthonormal only
/// to ~1e-7 (poses printed to 7 digits, float transforms).
double accurate_rotation_angle(const Mat3& C);

}  // namespace debias::geometry
