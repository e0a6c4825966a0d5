// Ground mesh: 16 m tiles around the track, each a 0.5 m height-field grid within
// ground_fine_extent of the track (road, curbs, lane markings resolved) and a 2 m grid of terrain
// beyond it. Tiles are built in parallel and appended in a fixed order, so the mesh (and every
// ray's answer) does not depend on the thread count.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "layout.hpp"

namespace debias::sim {
namespace {

constexpr double kTile = 16.0;

struct TileMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Material> materials;
};

// One height-field grid over the tile; `keep(center_sample, vertex_dists)` decides per cell.
template <class Keep>
void grid(const Layout& L, const Eigen::Vector2d& origin, double step, double max_dist, double z_offset, Keep keep,
          TileMesh& out) {
  const int n = static_cast<int>(std::lround(kTile / step));
  std::vector<std::optional<GroundSample>> vs(static_cast<std::size_t>((n + 1) * (n + 1)));
  auto at = [&](int i, int j) -> std::optional<GroundSample>& { return vs[static_cast<std::size_t>(j * (n + 1) + i)]; };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) at(i, j) = L.ground(origin + Eigen::Vector2d(i * step, j * step), max_dist);
  std::vector<int> vid(vs.size(), -1);
  auto vertex = [&](int i, int j) {
    int& id = vid[static_cast<std::size_t>(j * (n + 1) + i)];
    if (id < 0) {
      id = static_cast<int>(out.vertices.size());
      const Eigen::Vector2d p = origin + Eigen::Vector2d(i * step, j * step);
      out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                static_cast<float>(at(i, j)->z + z_offset));
    }
    return id;
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const auto &a = at(i, j), &b = at(i + 1, j), &c = at(i, j + 1), &d = at(i + 1, j + 1);
      if (!a || !b || !c || !d) continue;
      const auto center = L.ground(origin + Eigen::Vector2d((i + 0.5) * step, (j + 0.5) * step), max_dist);
      if (!center) continue;
      const double dmin = std::min({a->nearest.dist, b->nearest.dist, c->nearest.dist, d->nearest.dist});
      if (!keep(*center, dmin)) continue;
      const Material m = Layout::material(center->surface, L.district(center->nearest.foot));
      const int ia = vertex(i, j), ib = vertex(i + 1, j), ic = vertex(i, j + 1), id = vertex(i + 1, j + 1);
      out.triangles.emplace_back(ia, ib, id);
      out.triangles.emplace_back(ia, id, ic);
      out.materials.push_back(m);
      out.materials.push_back(m);
    }
  }
}

}  // namespace

void add_ground(World& world, const Layout& L) {
  const auto& cfg = L.config();
  const double fine = cfg.ground_fine_extent, far = cfg.ground_extent;
  // Tiles that can hold ground: near some track sample (sampled every 4 m).
  std::set<std::pair<std::int64_t, std::int64_t>> keys;
  const auto& s = L.index().samples();
  const double reach = far + kTile;
  for (std::size_t i = 0; i < s.size(); i += 4) {
    const auto x0 = static_cast<std::int64_t>(std::floor((s[i].x() - reach) / kTile));
    const auto x1 = static_cast<std::int64_t>(std::floor((s[i].x() + reach) / kTile));
    const auto y0 = static_cast<std::int64_t>(std::floor((s[i].y() - reach) / kTile));
    const auto y1 = static_cast<std::int64_t>(std::floor((s[i].y() + reach) / kTile));
    for (auto x = x0; x <= x1; ++x)
      for (auto y = y0; y <= y1; ++y) {
        const Eigen::Vector2d c((static_cast<double>(x) + 0.5) * kTile, (static_cast<double>(y) + 0.5) * kTile);
        if ((c - s[i].head<2>()).norm() <= reach) keys.emplace(x, y);
      }
  }
  const std::vector<std::pair<std::int64_t, std::int64_t>> tiles(keys.begin(), keys.end());
  std::vector<TileMesh> meshes(tiles.size());
  tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t t) {
    const Eigen::Vector2d origin(static_cast<double>(tiles[t].first) * kTile,
                                 static_cast<double>(tiles[t].second) * kTile);
    const Eigen::Vector2d center = origin + Eigen::Vector2d(kTile / 2, kTile / 2);
    const auto nc = L.index().nearest(center, far + kTile);
    if (!nc.found) return;
    if (nc.dist < fine + kTile) {
      grid(
          L, origin, 0.5, fine + 1.0, 0.0,
          [&](const GroundSample& c, double /*dmin*/) { return c.nearest.dist <= fine; }, meshes[t]);
    }
    // Terrain overlaps the fine grid by a 4 m band, 3 cm lower, so there is no crack between them,
    // and it never reaches the curbs (where a coarse cell would cut through the step).
    grid(
        L, origin, 2.0, far, -0.03,
        [&](const GroundSample& c, double dmin) { return dmin >= fine - 4.0 && c.nearest.dist <= far; }, meshes[t]);
  });
  for (auto& m : meshes) {
    if (!m.triangles.empty()) world.add_triangles(m.vertices, m.triangles, m.materials);
    m = TileMesh{};
  }
}

}  // namespace debias::sim
