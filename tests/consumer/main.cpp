// Scores a straight 200 m drive (poses 1 m apart) with 1 % scale error. The devkit's 100 m
// segment ends at the first frame beyond 100 m, 101 m on, and divides the 1.01 m error by the
// nominal 100 m: 1.01 %.
#include <cmath>
#include <cstdio>

#include "debias/eval/kitti_metric.hpp"

int main() {
  debias::eval::Trajectory gt, result;
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T(2, 3) = i;  // camera frame: forward is z
    gt.push_back(T);
    T(2, 3) = 1.01 * i;
    result.push_back(T);
  }
  const auto m = debias::eval::evaluate_sequence("line", gt, result);
  std::printf("t_err %.6f %% over %zu segments\n", m.metrics.t_err_pct, m.metrics.segments);
  return std::abs(m.metrics.t_err_pct - 1.01) < 1e-9 ? 0 : 1;
}
