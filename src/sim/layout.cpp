#include "layout.hpp"

#include <algorithm>
#include <cmath>

#include "debias/sim/world_gen.hpp"
#include "rng.hpp"

namespace debias::sim {

Layout::Layout(const WorldConfig& config, const PathIndex& index, std::uint64_t seed)
    : config_(config), index_(index), seed_(seed) {}

District Layout::district(const Eigen::Vector2d& p) const {
  switch (config_.scene) {
    case Scene::kStreet:
      break;
    case Scene::kTunnel:
      return District::kTunnel;
    case Scene::kOpenField:
      return District::kOpen;
    case Scene::kHighway:
      return District::kHighway;
  }
  const auto ix = static_cast<std::int64_t>(std::floor(p.x() / config_.district_size));
  const auto iy = static_cast<std::int64_t>(std::floor(p.y() / config_.district_size));
  const double u = rng::Stream(rng::hash(seed_, 0xD157ULL, rng::cell_key(ix, iy))).uniform();
  if (u < 0.35) return District::kUrban;
  if (u < 0.75) return District::kResidential;
  if (u < 0.87) return District::kOpen;
  return District::kHighway;
}

double Layout::road_half(District d) const {
  return d == District::kHighway ? 1.6 * config_.road_half_width : config_.road_half_width;
}

double Layout::sidewalk(District d) const {
  if (d == District::kTunnel) return config_.tunnel_walkway;
  return (d == District::kUrban || d == District::kResidential) ? config_.sidewalk_width : 0.0;
}

double Layout::terrain_noise(const Eigen::Vector2d& p) const {
  // Value noise on a 12 m lattice, bilinear with smoothstep weights: gentle undulation.
  constexpr double L = 12.0;
  const double fx = p.x() / L, fy = p.y() / L;
  const auto ix = static_cast<std::int64_t>(std::floor(fx)), iy = static_cast<std::int64_t>(std::floor(fy));
  const double tx = fx - std::floor(fx), ty = fy - std::floor(fy);
  auto v = [&](std::int64_t a, std::int64_t b) {
    return rng::Stream(rng::hash(seed_, 0x7E44ULL, rng::cell_key(a, b))).uniform(-1.0, 1.0);
  };
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  return (1 - sy) * ((1 - sx) * v(ix, iy) + sx * v(ix + 1, iy)) +
         sy * ((1 - sx) * v(ix, iy + 1) + sx * v(ix + 1, iy + 1));
}

std::optional<GroundSample> Layout::ground(const Eigen::Vector2d& p, double max_dist) const {
  GroundSample g;
  g.nearest = index_.nearest(p, max_dist);
  if (!g.nearest.found) return std::nullopt;
  const District dist = district(g.nearest.foot);
  const double W = road_half(dist), sw = sidewalk(dist);
  const double d = g.nearest.dist;
  const double road_z = g.nearest.z - config_.sensor_height;
  const double edge_z = road_z - config_.crown_slope * W;
  if (d <= W) {
    g.z = road_z - config_.crown_slope * d;
    const bool lane =
        std::abs(d - 1.75) < 0.25 &&
        ((static_cast<std::int64_t>(std::floor(p.x() / 3.0)) + static_cast<std::int64_t>(std::floor(p.y() / 3.0))) &
         1) == 0;
    const bool edge_line = dist != District::kResidential && d > W - 0.5 && d < W - 0.2;
    g.surface = (lane || edge_line) ? Surface::kLaneMark : Surface::kRoad;
    return g;
  }
  double base = edge_z;
  double e = W;
  if (sw > 0) {
    const double top = edge_z + config_.curb_height;
    if (d <= W + sw) {
      // Sidewalks rise 1% away from the road so that rain runs to the gutter.
      g.z = top + 0.01 * (d - W);
      g.surface = d < W + 0.3 ? Surface::kCurb : Surface::kSidewalk;
      return g;
    }
    base = top + 0.01 * sw;
    e = W + sw;
  }
  const double amp = dist == District::kOpen ? 0.8 : (dist == District::kHighway ? 0.3 : 0.15);
  const double ramp = std::clamp((d - e) / 12.0, 0.0, 1.0);
  // Open land starts with a shallow ditch beside the road.
  const double ditch = sw > 0 ? -0.03 : -0.25 * std::clamp((d - e) / 2.0, 0.0, 1.0);
  g.z = base + ditch + amp * ramp * terrain_noise(p);
  g.surface = Surface::kTerrain;
  return g;
}

double Layout::ground_z(const Eigen::Vector2d& p) const {
  const auto g = ground(p, config_.ground_extent + 50.0);
  return g ? g->z : index_.nearest(p, 1e9).z - config_.sensor_height;
}

Material Layout::material(Surface s, District d) {
  switch (s) {
    case Surface::kRoad:
      return {0.16f, false};
    case Surface::kLaneMark:
      return {0.62f, false};
    case Surface::kCurb:
      return {0.34f, false};
    case Surface::kSidewalk:
      return {0.27f, false};
    case Surface::kTerrain:
      return {d == District::kOpen ? 0.38f : 0.30f, false};  // vegetation is bright in NIR
  }
  return {};
}

namespace {
geometry::Trajectory extend_track(const geometry::Trajectory& T_w_s, double length) {
  // The road goes on beyond the first and last pose (straight along the heading there), so a
  // short snippet sees a street to the sensor's range, not a patch of world around a few metres.
  auto heading = [](const geometry::Mat4& T) {
    Eigen::Vector3d f = T.block<3, 1>(0, 0);
    f.z() = 0;
    return f.norm() > 1e-6 ? Eigen::Vector3d(f.normalized()) : Eigen::Vector3d(Eigen::Vector3d::UnitX());
  };
  geometry::Trajectory out;
  const Eigen::Vector3d h0 = heading(T_w_s.front()), h1 = heading(T_w_s.back());
  for (double s = length; s > 0; s -= 2.0) {
    geometry::Mat4 T = T_w_s.front();
    T.block<3, 1>(0, 3) -= s * h0;
    out.push_back(T);
  }
  out.insert(out.end(), T_w_s.begin(), T_w_s.end());
  for (double s = 2.0; s <= length; s += 2.0) {
    geometry::Mat4 T = T_w_s.back();
    T.block<3, 1>(0, 3) += s * h1;
    out.push_back(T);
  }
  return out;
}
}  // namespace

World generate_world(const WorldConfig& config, const geometry::Trajectory& T_w_s, std::uint64_t seed) {
  if (T_w_s.empty()) throw std::invalid_argument("generate_world: empty trajectory");
  const PathIndex index(extend_track(T_w_s, 130.0), 1.0, 16.0);
  const Layout layout(config, index, seed);
  World world;
  add_ground(world, layout);
  if (config.scene == Scene::kTunnel) {
    add_tunnel(world, layout);
  } else {
    add_objects(world, layout);
  }
  world.commit();
  return world;
}

}  // namespace debias::sim
