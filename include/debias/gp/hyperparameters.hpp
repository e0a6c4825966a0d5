#pragma once
// Hyperparameters of the squared-exponential ARD kernel with Gaussian noise.
#include <Eigen/Core>

namespace debias::gp {

/// SE-ARD kernel plus white noise (the paper's Sec. III-B kernel, with the standard minus sign):
///   k(x, x') = sf^2 exp(-1/2 sum_d (x_d - x'_d)^2 / l_d^2),   y = f(x) + e,  e ~ N(0, sn^2).
/// Everything is stored as natural logarithms because that is what the optimizer moves and what
/// gradients are taken with respect to. Packed order (gradients, optimizer vectors):
///   [log l_1 .. log l_D, log sf, log sn].
struct Hyperparameters {
  Eigen::VectorXd log_length;  ///< log l_d, one per input dimension
  double log_sf = 0.0;         ///< log sigma_f (signal standard deviation)
  double log_sn = 0.0;         ///< log sigma_n (noise standard deviation)

  [[nodiscard]] int dim() const { return static_cast<int>(log_length.size()); }
  [[nodiscard]] int size() const { return dim() + 2; }
  [[nodiscard]] Eigen::VectorXd pack() const {
    Eigen::VectorXd v(size());
    v << log_length, log_sf, log_sn;
    return v;
  }
  static Hyperparameters unpack(const Eigen::VectorXd& v) {
    Hyperparameters h;
    const Eigen::Index d = v.size() - 2;
    h.log_length = v.head(d);
    h.log_sf = v(d);
    h.log_sn = v(d + 1);
    return h;
  }
};

}  // namespace debias::gp
