#pragma once
// The simulated scene: triangles (ground, boxes), cylinders (poles, trunks) and spheres
// (canopies) with a material each, ray cast with Embree 3 (hidden behind this interface, so
// Embree stays a private dependency of debias::sim).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::sim {

/// Surface seen by the laser at 905 nm.
struct Material {
  float albedo = 0.2f;  ///< diffuse reflectivity in [0, 1]
  bool retro = false;   ///< retro-reflective: returns ~albedo at any incidence (signs, plates)
};

/// A ray in world coordinates (dir must be unit length).
struct Ray {
  Eigen::Vector3f origin;
  Eigen::Vector3f dir;
  float tmax = 1e30f;
};

/// Nearest intersection along a ray.
struct Hit {
  float t = 0.0f;              ///< range along the ray [m]
  float cos_incidence = 0.0f;  ///< |cos| of the angle between ray and surface normal
  Material material;
  bool valid = false;
};

/// A static scene. Build with the add_* calls, then commit() once; after that cast() is
/// thread-safe and deterministic (the nearest hit does not depend on the BVH build order).
class World {
 public:
  World();
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Triangles with one material each (indices into `vertices`).
  void add_triangles(std::span<const Eigen::Vector3f> vertices, std::span<const Eigen::Vector3i> triangles,
                     std::span<const Material> materials);
  /// Axis-aligned box of half extents `half` placed by `pose` (box frame -> world), 12 triangles.
  void add_box(const geometry::Mat4& pose, const Eigen::Vector3d& half, const Material& material);
  /// Square planar patch of half size `half` centred at `center` with unit normal `normal`.
  void add_plane(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double half, const Material& material);
  /// Capped cylinder from `base` to `top` (an exact quadric in Embree, not a faceted mesh).
  void add_cylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& top, double radius, const Material& material);
  /// Sphere (exact).
  void add_sphere(const Eigen::Vector3d& center, double radius, const Material& material);

  /// Builds the acceleration structure; no add_* afterwards.
  void commit();
  [[nodiscard]] bool committed() const;

  /// Casts every ray (in packets of 16) and writes the nearest hit per ray.
  void cast(std::span<const Ray> rays, std::span<Hit> hits) const;

  [[nodiscard]] std::size_t triangle_count() const;
  [[nodiscard]] std::size_t cylinder_count() const;
  [[nodiscard]] std::size_t sphere_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace debias::sim
