#include <string>

#include "debias/base/error.hpp"
#include "debias/correction/correction.hpp"

namespace debias::correction {

using geometry::Mat4;

std::vector<Vec6> kappa_window_errors(const Trajectory& gt_T_w_s, const Trajectory& odom_T_w_s, int kappa) {
  const auto n = static_cast<int>(gt_T_w_s.size());
  if (odom_T_w_s.size() != gt_T_w_s.size())
    throw InputError("kappa-window errors: ground truth has " + std::to_string(gt_T_w_s.size()) +
                     " poses but odometry has " + std::to_string(odom_T_w_s.size()));
  if (kappa < 1 || kappa >= n)
    throw InputError("kappa-window errors: kappa = " + std::to_string(kappa) + " must be in [1, " +
                     std::to_string(n - 1) + "] for " + std::to_string(n) + " poses");
  std::vector<Vec6> xi(static_cast<std::size_t>(n - kappa));
  for (int tau = kappa; tau < n; ++tau) {
    const auto a = static_cast<std::size_t>(tau - kappa);
    const auto b = static_cast<std::size_t>(tau);
    // T_{b,a} = T_{b,0} T_{a,0}^-1 = T_w_s(b)^-1 T_w_s(a). General inverses: poses read from
    // KITTI files are orthonormal only to ~1e-6, and the rigid inverse's error grows with |r|.
    const Mat4 gt_rel = gt_T_w_s[b].inverse() * gt_T_w_s[a];
    const Mat4 odom_rel = odom_T_w_s[b].inverse() * odom_T_w_s[a];
    xi[a] = geometry::se3_log(gt_rel * odom_rel.inverse());
  }
  return xi;
}

const base::EnumNames<Dof>& dof_names() {
  static const base::EnumNames<Dof> n{{{Dof::kX, {"x"}},
                                       {Dof::kY, {"y"}},
                                       {Dof::kZ, {"z"}},
                                       {Dof::kRoll, {"roll"}},
                                       {Dof::kPitch, {"pitch"}},
                                       {Dof::kYaw, {"yaw"}}}};
  return n;
}
Dof dof_from_string(const std::string& s) { return dof_names().parse(s, "degree of freedom"); }
std::string to_string(Dof d) { return dof_names().to(d); }

std::vector<Vec6> select_dofs(const std::vector<Vec6>& xi, const std::vector<Dof>& keep) {
  Vec6 mask = Vec6::Zero();
  for (Dof d : keep) {
    const int i = static_cast<int>(d);
    if (i < 0 || i > 5) throw InputError("select_dofs: degree of freedom " + std::to_string(i) + " is not in 0..5");
    mask(i) = 1.0;
  }
  std::vector<Vec6> out(xi.size());
  for (std::size_t i = 0; i < xi.size(); ++i) out[i] = xi[i].cwiseProduct(mask);
  return out;
}

}  // namespace debias::correction
