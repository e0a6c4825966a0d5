#pragma once
// A 64-ring lidar sweep of a simple scene, stored like a KITTI .bin (ring by ring, top ring
// first, each ring in increasing azimuth from the front), with the truth of every point.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "debias/io/scan.hpp"

namespace debias::test {

enum class Surface { kGround, kWall, kPole };

struct SyntheticScan {
  io::Scan scan;
  std::vector<Surface> surface;
  std::vector<Eigen::Vector3f> normal;  ///< true normal, oriented toward the sensor
};

/// Ground z = -height, a wall x = wall_x (only |y| < wall_half_width), a vertical pole of
/// radius pole_radius at (pole_x, pole_y). Reflectance 0.3, 0.95 on the wall where |y| < 0.5.
struct SceneOptions {
  float height = 1.73F;
  float wall_x = 12.0F;
  float wall_half_width = 15.0F;
  float pole_x = 6.0F, pole_y = 4.0F, pole_radius = 0.4F;
  int rings = 64;
  int columns = 2000;
  float max_range = 80.0F;
  float ground_slope = 0.0F;         ///< ground z = -height + ground_slope * x (a ramp ahead)
  float range_noise = 0.0F;          ///< metres, Gaussian, along the ray (seeded, reproducible)
  float back_wall_x = 0.0F;          ///< < 0: a second wall behind, x = back_wall_x, |y| < 30 m
  bool clockwise_from_back = false;  ///< rings start behind and turn clockwise (the simulator's order)
};

inline SyntheticScan make_scene(const SceneOptions& o = {}) {
  SyntheticScan s;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int r = 0; r < o.rings; ++r) {
    const double el = (2.0 - 26.8 * r / (o.rings - 1)) * std::numbers::pi / 180.0;
    for (int c = 0; c < o.columns; ++c) {
      const double az = o.clockwise_from_back ? std::numbers::pi - 2.0 * std::numbers::pi * (c + 0.25) / o.columns
                                              : 2.0 * std::numbers::pi * (c + 0.25) / o.columns;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double best = o.max_range;
      Surface what = Surface::kGround;
      Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
      // ground: z = -h + k x  ->  t (d.z - k d.x) = -h
      const double denom = d.z() - o.ground_slope * d.x();
      if (denom < 0.0) {
        const double t = -o.height / denom;
        if (t < best) {
          best = t;
          what = Surface::kGround;
          n = Eigen::Vector3d(-o.ground_slope, 0.0, 1.0).normalized();
        }
      }
      if (d.x() > 0.0) {
        const double t = o.wall_x / d.x();
        if (t < best && std::fabs(t * d.y()) < o.wall_half_width) {
          best = t;
          what = Surface::kWall;
          n = -Eigen::Vector3d::UnitX();
        }
      }
      if (o.back_wall_x < 0.0F && d.x() < 0.0) {
        const double t = o.back_wall_x / d.x();
        if (t < best && std::fabs(t * d.y()) < 30.0) {
          best = t;
          what = Surface::kWall;
          n = Eigen::Vector3d::UnitX();
        }
      }
      {  // pole: |(t d - c)_xy| = R
        const Eigen::Vector2d dxy(d.x(), d.y());
        const Eigen::Vector2d cxy(o.pole_x, o.pole_y);
        const double a = dxy.squaredNorm();
        const double b = -2.0 * dxy.dot(cxy);
        const double cc = cxy.squaredNorm() - static_cast<double>(o.pole_radius) * o.pole_radius;
        const double disc = b * b - 4.0 * a * cc;
        if (disc >= 0.0) {
          const double t = (-b - std::sqrt(disc)) / (2.0 * a);
          if (t > 0.0 && t < best) {
            best = t;
            what = Surface::kPole;
            const Eigen::Vector2d radial = (t * dxy - cxy).normalized();
            n = Eigen::Vector3d(radial.x(), radial.y(), 0.0);
          }
        }
      }
      if (best >= o.max_range) continue;
      const Eigen::Vector3d p = (best + static_cast<double>(o.range_noise) * noise(rng)) * d;
      const bool bright = what == Surface::kWall && std::fabs(p.y()) < 0.5;
      s.scan.points.push_back(
          {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), bright ? 0.95F : 0.3F});
      s.surface.push_back(what);
      s.normal.push_back(n.cast<float>());
    }
  }
  return s;
}

}  // namespace debias::test
