#pragma once
// Odometry errors over a window of kappa frames and the correction of Algorithm 1 of
// Tang, Yoon, Pomerleau, Barfoot, "Learning a Bias Correction for Lidar-only Motion Estimation".
//
// Conventions (docs/architecture.md): a Trajectory holds T_w_s(k), which maps points of frame k into the
// world; the paper's T_{k,0} is its inverse. Relative motion over kappa frames is
//   T_{tau,tau-kappa} = T_{tau,0} T_{tau-kappa,0}^-1 = T_w_s(tau)^-1 T_w_s(tau-kappa),
// the window error (paper Sec. III, the regression target) is
//   T_err(tau) = T_gt(tau,tau-kappa) T_odom(tau,tau-kappa)^-1,   xi_err(tau) = ln(T_err(tau))^vee,
// with xi = [rho; phi] (translation first): z = rho_3, roll = phi_1, pitch = phi_2.
#include <string>
#include <vector>

#include "debias/base/enum_names.hpp"
#include "debias/geometry/se3.hpp"

namespace debias::correction {

using geometry::Trajectory;
using geometry::Vec6;

/// The kappa-window errors of an odometry trajectory against ground truth (both T_w_s, same
/// frame, same length N). Returns N - kappa rows; row i belongs to frame tau = kappa + i.
/// Throws InputError when the lengths differ or kappa is not in [1, N-1].
std::vector<Vec6> kappa_window_errors(const Trajectory& gt_T_w_s, const Trajectory& odom_T_w_s, int kappa);

/// Algorithm 1 of the paper: distributes a predicted window error xi*(tau) evenly over the
/// kappa frames of the window by correcting every frame-to-frame step,
///   T_corr(kappa-1,0) = T_odom(kappa-1,0),
///   T_corr(tau,0)     = exp((xi*(tau) / kappa)^) T_odom(tau,tau-1) T_corr(tau-1,0),  tau >= kappa.
/// Frames before kappa-1 keep the odometry. `xi_star` is indexed like kappa_window_errors
/// (row i is tau = kappa + i, N - kappa rows); DOF that are not corrected are simply zero.
/// Returns the corrected trajectory as T_w_s. Throws InputError on a size mismatch.
Trajectory apply_correction(const Trajectory& odom_T_w_s, const std::vector<Vec6>& xi_star, int kappa);

/// Moves a trajectory the fraction `alpha` of the way toward another of the same drive, step by
/// step: each frame-to-frame motion M_a(k) = T_a(k-1)^-1 T_a(k) becomes
/// M_a(k) exp(alpha ln(M_a(k)^-1 M_b(k))), chained from T_a(0). alpha 0 gives `a`, 1 gives `b`
/// (both T_w_s, same length). Used to apply a correction that was computed whole (the
/// calibrate stage's rerun odometry) at a fraction of its size. InputError on a size mismatch.
Trajectory blend_motions(const Trajectory& a, const Trajectory& b, double alpha);

/// Degrees of freedom of xi = [rho; phi] by index: x, y, z, roll, pitch, yaw.
enum class Dof { kX = 0, kY = 1, kZ = 2, kRoll = 3, kPitch = 4, kYaw = 5 };
const base::EnumNames<Dof>& dof_names();
Dof dof_from_string(const std::string& s);  ///< InputError for anything but x, y, z, roll, pitch, yaw
std::string to_string(Dof d);

/// Keeps the chosen DOF of every row and zeroes the others, e.g. {kZ, kRoll, kPitch} for the
/// paper's setting (Sec. IV: only z, roll and pitch are corrected).
std::vector<Vec6> select_dofs(const std::vector<Vec6>& xi, const std::vector<Dof>& keep);

}  // namespace debias::correction
