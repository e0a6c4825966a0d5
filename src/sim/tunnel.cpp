// A tunnel along the track (Scene::kTunnel): two smooth walls and a flat ceiling, built from
// boxes that follow the track in 2 m pieces, tilted with its slope. Pieces overlap by a margin so
// the outside of a bend shows no slit; a wall piece that would come near another stretch of the
// track (a loop closing, a crossing) is left out, so the road stays free. Nothing else is placed:
// no lamps, niches or signs, which is what makes motion along the axis nearly unobservable.
#include <algorithm>
#include <cmath>

#include "layout.hpp"

namespace debias::sim {
namespace {

constexpr std::size_t kStep = 2;    // track samples (1 m apart) per piece
constexpr double kMargin = 0.5;     // overlap at each end of a piece [m]
constexpr double kWallHalf = 0.25;  // half thickness of walls and ceiling [m]

// True if no track point lies within `clear` of the footprint of a box (half sizes along/out).
bool clear_of_track(const PathIndex& index, const Eigen::Vector2d& c, const Eigen::Vector2d& along,
                    const Eigen::Vector2d& out, double half_along, double half_out, double clear) {
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b) {
      const Eigen::Vector2d p = c + along * (half_along * a / 2.0) + out * (half_out * b / 2.0);
      if (index.nearest(p, clear).found) return false;
    }
  return true;
}

}  // namespace

void add_tunnel(World& world, const Layout& L) {
  const auto& cfg = L.config();
  const auto& s = L.index().samples();
  const double inner = L.road_half(District::kTunnel) + L.sidewalk(District::kTunnel);
  const Material concrete{0.30f, false}, ceiling{0.22f, false};
  for (std::size_t i = 0; i + 1 < s.size(); i += kStep) {
    const std::size_t j = std::min(i + kStep, s.size() - 1);
    const Eigen::Vector3d a = s[i], b = s[j];
    const Eigen::Vector3d d = b - a;
    if (d.head<2>().norm() < 1e-6) continue;
    const Eigen::Vector3d along = d.normalized();
    const Eigen::Vector3d left = Eigen::Vector3d(-d.y(), d.x(), 0.0).normalized();
    const Eigen::Vector3d up = along.cross(left);
    geometry::Mat3 C;
    C.col(0) = along;
    C.col(1) = left;
    C.col(2) = up;
    const Eigen::Vector3d road = 0.5 * (a + b) - cfg.sensor_height * up;  // road centre under the track
    const double half_len = 0.5 * d.norm() + kMargin;
    // Walls reach from below the walkway to into the ceiling slab.
    const double z_lo = -1.0, z_hi = cfg.tunnel_height + kWallHalf;
    for (const double side : {1.0, -1.0}) {
      const Eigen::Vector3d c = road + side * (inner + kWallHalf) * left + 0.5 * (z_lo + z_hi) * up;
      if (!clear_of_track(L.index(), c.head<2>(), along.head<2>().normalized(), left.head<2>(), half_len, kWallHalf,
                          inner - 0.1))
        continue;
      world.add_box(geometry::make_pose(C, c), Eigen::Vector3d(half_len, kWallHalf, 0.5 * (z_hi - z_lo)), concrete);
    }
    const Eigen::Vector3d c = road + (cfg.tunnel_height + kWallHalf) * up;
    world.add_box(geometry::make_pose(C, c), Eigen::Vector3d(half_len, inner + 2 * kWallHalf, kWallHalf), ceiling);
  }
}

}  // namespace debias::sim
