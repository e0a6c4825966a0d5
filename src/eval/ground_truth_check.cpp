#include "debias/eval/ground_truth_check.hpp"

#include <cmath>

namespace debias::eval {

std::vector<RepeatedMotion> find_repeated_motion(const geometry::Trajectory& poses,
                                                 const RepeatedMotionOptions& options) {
  std::vector<RepeatedMotion> out;
  if (poses.size() < 3) return out;
  std::vector<geometry::Mat4> rel;
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) rel.push_back(geometry::se3_inverse(poses[k]) * poses[k + 1]);
  // same(i): rel[i] ~ rel[i + 1]. A run same(a .. b - 1) makes rel[a .. b] alike: poses a .. b + 1.
  const auto same = [&](std::size_t i) {
    const Eigen::Matrix3d dR = rel[i].topLeftCorner<3, 3>().transpose() * rel[i + 1].topLeftCorner<3, 3>();
    const double dt = (rel[i + 1].topRightCorner<3, 1>() - rel[i].topRightCorner<3, 1>()).norm();
    return rel[i + 1].topRightCorner<3, 1>().norm() > options.min_step_m &&
           geometry::accurate_rotation_angle(dR) * 180.0 / M_PI < options.max_rotation_change_deg &&
           dt < options.max_translation_change_m;
  };
  std::size_t i = 0;
  while (i + 1 < rel.size()) {
    if (!same(i)) {
      ++i;
      continue;
    }
    std::size_t b = i;
    while (b + 1 < rel.size() && same(b)) ++b;
    const RepeatedMotion r{i, b + 1};
    if (r.last_frame - r.first_frame + 1 >= options.min_frames) out.push_back(r);
    i = b;
  }
  return out;
}

}  // namespace debias::eval
