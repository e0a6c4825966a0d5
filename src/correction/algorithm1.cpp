#include <string>

#include "debias/correction/correction.hpp"
#include "debias/io/error.hpp"

namespace debias::correction {

using geometry::Mat4;
using geometry::se3_inverse;

Trajectory apply_correction(const Trajectory& odom_T_w_s, const std::vector<Vec6>& xi_star, int kappa) {
  const auto n = static_cast<int>(odom_T_w_s.size());
  if (kappa < 1 || kappa >= n)
    throw InputError("correction: kappa = " + std::to_string(kappa) + " must be in [1, " +
                     std::to_string(n - 1) + "] for " + std::to_string(n) + " poses");
  if (static_cast<int>(xi_star.size()) != n - kappa)
    throw InputError("correction: " + std::to_string(xi_star.size()) + " predicted errors for " +
                     std::to_string(n) + " poses and kappa = " + std::to_string(kappa) +
                     " (expected " + std::to_string(n - kappa) + ")");
  Trajectory corrected(odom_T_w_s.begin(), odom_T_w_s.end());
  // Recursion on T_corr(tau,0) (world -> sensor), as Algorithm 1 writes it.
  Mat4 T_corr_prev = se3_inverse(odom_T_w_s[static_cast<std::size_t>(kappa - 1)]);
  for (int tau = kappa; tau < n; ++tau) {
    const auto t = static_cast<std::size_t>(tau);
    const Mat4 odom_step = se3_inverse(odom_T_w_s[t]) * odom_T_w_s[t - 1];  // T_odom(tau,tau-1)
    const Vec6 step_correction = xi_star[t - static_cast<std::size_t>(kappa)] / kappa;
    const Mat4 T_corr = geometry::se3_exp(step_correction) * odom_step * T_corr_prev;
    corrected[t] = se3_inverse(T_corr);
    T_corr_prev = T_corr;
  }
  return corrected;
}

}  // namespace debias::correction
