#include <string>

#include "debias/base/error.hpp"
#include "debias/correction/correction.hpp"

namespace debias::correction {

using geometry::Mat4;

Trajectory apply_correction(const Trajectory& odom_T_w_s, const std::vector<Vec6>& xi_star, int kappa) {
  const auto n = static_cast<int>(odom_T_w_s.size());
  if (kappa < 1 || kappa >= n)
    throw InputError("correction: kappa = " + std::to_string(kappa) + " must be in [1, " + std::to_string(n - 1) +
                     "] for " + std::to_string(n) + " poses");
  if (static_cast<int>(xi_star.size()) != n - kappa)
    throw InputError("correction: " + std::to_string(xi_star.size()) + " predicted errors for " + std::to_string(n) +
                     " poses and kappa = " + std::to_string(kappa) + " (expected " + std::to_string(n - kappa) + ")");
  Trajectory corrected(odom_T_w_s.begin(), odom_T_w_s.end());
  // Algorithm 1 written on T_w_s = T_{k,0}^-1:
  //   T_w_s_corr(tau) = T_w_s_corr(tau-1) T_odom(tau,tau-1)^-1 exp(-(xi*(tau)/kappa)^).
  // Same recursion, but composing world-frame poses with small frame-to-frame motions keeps the
  // rounding error ~1e-13 m over thousands of frames; the T_{k,0} form multiplies rotation
  // rounding by the distance from the origin at every step (1e-8 m after 270 KITTI frames).
  for (int tau = kappa; tau < n; ++tau) {
    const auto t = static_cast<std::size_t>(tau);
    // The general inverse, because poses that went through many products or a text file are
    // orthonormal only to 1e-13..1e-6, and the rigid inverse's error then grows with |r|.
    const Mat4 odom_step_inv = odom_T_w_s[t - 1].inverse() * odom_T_w_s[t];  // T_odom(tau,tau-1)^-1
    const Vec6 step_correction = xi_star[t - static_cast<std::size_t>(kappa)] / kappa;
    corrected[t] = corrected[t - 1] * odom_step_inv * geometry::se3_exp(-step_correction);
  }
  return corrected;
}

Trajectory blend_motions(const Trajectory& a, const Trajectory& b, double alpha) {
  if (a.size() != b.size()) {
    throw InputError("blend_motions: trajectories of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                     " poses");
  }
  Trajectory out;
  out.reserve(a.size());
  if (a.empty()) return out;
  out.push_back(a.front());
  for (std::size_t k = 1; k < a.size(); ++k) {
    const geometry::Mat4 step_a = geometry::se3_inverse(a[k - 1]) * a[k];
    const geometry::Mat4 step_b = geometry::se3_inverse(b[k - 1]) * b[k];
    const Vec6 toward = geometry::se3_log(geometry::se3_inverse(step_a) * step_b);
    out.push_back(out.back() * step_a * geometry::se3_exp(alpha * toward));
  }
  return out;
}

}  // namespace debias::correction
