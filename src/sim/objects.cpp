// Street furniture and buildings, generated per object cell from hash(seed, cell).
//
// An object is anchored at the track point nearest to its cell's centre and set back from the
// track by a drawn distance; it is kept only if that anchor lies inside the cell (so each place
// gets at most one object of a kind, however many frames or revisits see it) and if its
// footprint stays clear of the road wherever the track passes nearby.
#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>

#include "layout.hpp"
#include "rng.hpp"

namespace debias::sim {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

struct Frame2 {
  Vec2 pos;    // footprint centre
  Vec2 along;  // unit, parallel to the track
  Vec2 out;    // unit, away from the track
};

class Placer {
 public:
  Placer(World& w, const Layout& L, std::int64_t ix, std::int64_t iy)
      : w_(w), L_(L), ix_(ix), iy_(iy), cell_(L.config().object_cell) {
    center_ = Vec2((static_cast<double>(ix) + 0.5) * cell_, (static_cast<double>(iy) + 0.5) * cell_);
    near_ = L.index().nearest(center_, 80.0);
  }
  [[nodiscard]] bool valid() const { return near_.found; }
  [[nodiscard]] double dist() const { return near_.dist; }
  [[nodiscard]] District district() const { return L_.district(near_.foot); }
  [[nodiscard]] const Vec2& center() const { return center_; }

  /// Footprint centre `offset` from the track on this cell's side, `shift` along it.
  [[nodiscard]] std::optional<Frame2> anchor(double offset, double shift = 0.0) const {
    Frame2 f{near_.foot + near_.normal * offset + near_.tangent * shift, near_.tangent, near_.normal};
    if (std::floor(f.pos.x() / cell_) != static_cast<double>(ix_) ||
        std::floor(f.pos.y() / cell_) != static_cast<double>(iy_))
      return std::nullopt;
    return f;
  }
  /// True if the rectangle (half sizes along/out) keeps `clear` metres from every track point.
  [[nodiscard]] bool clear(const Frame2& f, double half_along, double half_out, double clear) const {
    for (int a = -2; a <= 2; ++a)
      for (int b = -2; b <= 2; ++b) {
        const Vec2 p = f.pos + f.along * (half_along * a / 2.0) + f.out * (half_out * b / 2.0);
        if (L_.index().nearest(p, clear).found) return false;
      }
    return true;
  }
  [[nodiscard]] double ground(const Vec2& p) const { return L_.ground_z(p); }

  void box(const Frame2& f, double half_along, double half_out, double z0, double z1, Material m) {
    geometry::Mat3 C;
    C.col(0) = Vec3(f.along.x(), f.along.y(), 0);
    C.col(1) = Vec3(f.out.x(), f.out.y(), 0);
    C.col(2) = Vec3::UnitZ();
    const Vec3 c(f.pos.x(), f.pos.y(), 0.5 * (z0 + z1));
    w_.add_box(geometry::make_pose(C, c), Vec3(half_along, half_out, 0.5 * (z1 - z0)), m);
  }
  void cylinder(const Vec2& p, double z0, double z1, double r, Material m) {
    w_.add_cylinder(Vec3(p.x(), p.y(), z0), Vec3(p.x(), p.y(), z1), r, m);
  }
  void sphere(const Vec2& p, double z, double r, Material m) { w_.add_sphere(Vec3(p.x(), p.y(), z), r, m); }

 private:
  World& w_;
  const Layout& L_;
  std::int64_t ix_, iy_;
  double cell_;
  Vec2 center_;
  PathIndex::Nearest near_;
};

Material facade(rng::Stream& s) { return {static_cast<float>(s.uniform(0.12, 0.45)), false}; }

void building(Placer& P, rng::Stream& s, double inner, double depth, double h_lo, double h_hi, double len_lo) {
  const double half_len = 0.5 * s.uniform(len_lo, 8.0);
  const auto f = P.anchor(inner + depth / 2);
  if (!f || !P.clear(*f, half_len, depth / 2, inner - 0.3)) return;
  const double z0 = std::min(P.ground(f->pos - f->out * depth / 2), P.ground(f->pos)) - 0.3;
  const double h = s.uniform(h_lo, h_hi);
  const Material m = facade(s);
  if (s.chance(0.45)) {
    // Two wings with different setbacks: a facade recess (entrance, courtyard) between them.
    const double recess = s.uniform(0.6, 2.5);
    const double split = s.uniform(-0.4, 0.4) * half_len;
    Frame2 a = *f, b = *f;
    const double la = (split + half_len) / 2, lb = (half_len - split) / 2;
    a.pos = f->pos - f->along * (half_len - la);
    b.pos = f->pos + f->along * (half_len - lb) + f->out * (recess / 2);
    P.box(a, la, depth / 2, z0, z0 + h, m);
    P.box(b, lb, std::max(1.0, depth / 2 - recess / 2), z0, z0 + h * s.uniform(0.7, 1.2), m);
  } else {
    P.box(*f, half_len, depth / 2, z0, z0 + h, m);
  }
}

void parked_car(Placer& P, rng::Stream& s, double road_half) {
  const double off = road_half - 1.15;
  const double shift = s.uniform(-2.0, 2.0);
  const auto f = P.anchor(off, shift);
  if (!f || off - 0.95 < Layout::kFreeHalf || !P.clear(*f, 2.3, 0.95, Layout::kFreeHalf)) return;
  const double z0 = P.ground(f->pos);
  const Material paint{static_cast<float>(s.uniform(0.05, 0.6)), false};
  P.box(*f, 2.2, 0.9, z0 + 0.25, z0 + 0.95, paint);  // body
  Frame2 cabin = *f;
  cabin.pos -= f->along * 0.3;
  P.box(cabin, 1.2, 0.8, z0 + 0.95, z0 + 1.5, Material{0.08f, false});  // glass absorbs a lot
}

void pole(Placer& P, rng::Stream& s, double off, bool sign) {
  const auto f = P.anchor(off, s.uniform(-3.0, 3.0));
  if (!f || !P.clear(*f, 0.3, 0.3, off - 0.5)) return;
  const double z0 = P.ground(f->pos) - 0.2;
  if (sign) {
    const double h = s.uniform(2.2, 3.0);
    P.cylinder(f->pos, z0, z0 + h, 0.04, Material{0.3f, false});
    // The plate faces oncoming traffic and is retro-reflective like real traffic signs.
    Frame2 plate{f->pos + f->along * 0.05, f->out, -f->along};
    P.box(plate, 0.35, 0.015, z0 + h - 0.1, z0 + h + 0.6, Material{0.95f, true});
  } else {
    P.cylinder(f->pos, z0, z0 + s.uniform(6.0, 9.0), s.uniform(0.08, 0.14), Material{0.35f, false});
  }
}

void tree(Placer& P, rng::Stream& s, double off, double shift) {
  const auto f = P.anchor(off, shift);
  if (!f || !P.clear(*f, 0.5, 0.5, off - 0.6)) return;
  const double z0 = P.ground(f->pos) - 0.2;
  const double trunk = s.uniform(1.8, 3.5);
  P.cylinder(f->pos, z0, z0 + trunk + 0.5, s.uniform(0.12, 0.35), Material{0.22f, false});
  const double r = s.uniform(1.2, 2.8);
  // Canopies may overhang the sidewalk but never the free lane.
  const double rr = std::min(r, off - Layout::kFreeHalf - 0.5);
  if (rr < 0.6) return;
  const Material leaves{static_cast<float>(s.uniform(0.35, 0.55)), false};
  P.sphere(f->pos, z0 + trunk + rr, rr, leaves);
  if (s.chance(0.5)) P.sphere(f->pos + f->along * (0.6 * rr), z0 + trunk + 1.3 * rr, 0.7 * rr, leaves);
}

void fence(Placer& P, rng::Stream& s, double off, bool wall) {
  const auto f = P.anchor(off);
  const double half = s.uniform(2.5, 4.0);
  if (!f || !P.clear(*f, half, 0.15, off - 0.4)) return;
  const double z0 = P.ground(f->pos) - 0.1;
  if (wall) {
    P.box(*f, half, 0.12, z0, z0 + s.uniform(1.0, 2.4), Material{static_cast<float>(s.uniform(0.2, 0.4)), false});
  } else {
    // Picket fence: posts every 2 m and a rail, so lasers see through it in places.
    for (double a = -half; a <= half + 1e-9; a += 2.0)
      P.cylinder(f->pos + f->along * a, z0, z0 + 1.2, 0.05, Material{0.3f, false});
    Frame2 rail = *f;
    P.box(rail, half, 0.03, z0 + 0.8, z0 + 1.05, Material{0.3f, false});
  }
}

void generate_cell(World& w, const Layout& L, std::int64_t ix, std::int64_t iy) {
  Placer P(w, L, ix, iy);
  if (!P.valid()) return;
  const District d = P.district();
  const double W = L.road_half(d), sw = L.sidewalk(d), dens = L.config().density;
  auto stream = [&](std::uint64_t tag) { return rng::Stream(rng::hash(L.seed(), tag, rng::cell_key(ix, iy))); };
  auto s_build = stream(1), s_car = stream(2), s_pole = stream(3), s_tree = stream(4), s_fence = stream(5);
  switch (d) {
    case District::kUrban:
      if (s_build.chance(0.85 * dens)) {
        // Locals fix the draw order (argument evaluation order is unspecified).
        const double setback = s_build.uniform(0.3, 3.0), depth = s_build.uniform(8, 16);
        building(P, s_build, W + sw + setback, depth, 6, 22, 5.0);
      }
      if (s_car.chance(0.45 * dens)) parked_car(P, s_car, W);
      if (s_pole.chance(0.35 * dens)) pole(P, s_pole, W + 0.45, s_pole.chance(0.3));
      if (s_tree.chance(0.2 * dens)) tree(P, s_tree, W + sw - 0.7, s_tree.uniform(-3, 3));
      break;
    case District::kResidential:
      if (s_build.chance(0.6 * dens)) {
        const double setback = s_build.uniform(3.0, 9.0), depth = s_build.uniform(7, 12);
        building(P, s_build, W + sw + setback, depth, 4, 9, 6.0);
      }
      if (s_fence.chance(0.55 * dens)) fence(P, s_fence, W + sw + 0.3, s_fence.chance(0.5));
      if (s_car.chance(0.35 * dens)) parked_car(P, s_car, W);
      if (s_tree.chance(0.5 * dens)) {
        const double off = W + sw - 0.8 + s_tree.uniform(0, 1.5), shift = s_tree.uniform(-3, 3);
        tree(P, s_tree, off, shift);
      }
      if (s_pole.chance(0.2 * dens)) pole(P, s_pole, W + 0.45, s_pole.chance(0.4));
      break;
    case District::kOpen:
      if (s_tree.chance(0.2 * dens)) {
        const double off = W + s_tree.uniform(3.0, 40.0), shift = s_tree.uniform(-3, 3);
        tree(P, s_tree, off, shift);
      }
      if (s_fence.chance(0.3 * dens)) fence(P, s_fence, W + 2.0, false);
      if (s_pole.chance(0.1 * dens)) pole(P, s_pole, W + 1.0, s_pole.chance(0.5));
      if (s_build.chance(0.04 * dens)) {
        const double setback = s_build.uniform(20, 40), depth = s_build.uniform(8, 14);
        building(P, s_build, W + setback, depth, 4, 8, 6.0);
      }
      break;
    case District::kHighway:
      // Guard rail on posts, continuous along the road.
      if (const auto f = P.anchor(W + 0.6); f && P.clear(*f, 4.05, 0.1, W + 0.3)) {
        const double z0 = P.ground(f->pos);
        P.box(*f, 4.05, 0.05, z0 + 0.45, z0 + 0.8, Material{0.5f, false});
        P.cylinder(f->pos, z0 - 0.1, z0 + 0.75, 0.07, Material{0.3f, false});
      }
      if (s_fence.chance(0.5 * dens)) {
        if (const auto f = P.anchor(W + 4.0); f && P.clear(*f, 4.05, 0.2, W + 3.5)) {
          const double z0 = P.ground(f->pos) - 0.2;
          P.box(*f, 4.05, 0.15, z0, z0 + s_fence.uniform(3.0, 4.5), Material{0.25f, false});
        }
      }
      if (s_pole.chance(0.2 * dens)) pole(P, s_pole, W + 1.2, s_pole.chance(0.3));
      if (s_tree.chance(0.15 * dens)) tree(P, s_tree, W + s_tree.uniform(8.0, 30.0), 0.0);
      break;
    case District::kTunnel:
      break;  // the tunnel's walls come from add_tunnel, not from cells
  }
}

}  // namespace

void add_objects(World& world, const Layout& L) {
  const double cell = L.config().object_cell;
  const double reach = 60.0;
  std::set<std::pair<std::int64_t, std::int64_t>> keys;
  const auto& s = L.index().samples();
  for (std::size_t i = 0; i < s.size(); i += 2) {
    const auto x0 = static_cast<std::int64_t>(std::floor((s[i].x() - reach) / cell));
    const auto x1 = static_cast<std::int64_t>(std::floor((s[i].x() + reach) / cell));
    const auto y0 = static_cast<std::int64_t>(std::floor((s[i].y() - reach) / cell));
    const auto y1 = static_cast<std::int64_t>(std::floor((s[i].y() + reach) / cell));
    for (auto x = x0; x <= x1; ++x)
      for (auto y = y0; y <= y1; ++y) keys.emplace(x, y);
  }
  // Sorted cell order: the same objects in the same order for the same seed.
  for (const auto& [x, y] : keys) generate_cell(world, L, x, y);
}

}  // namespace debias::sim
