#include "debias/sim/world.hpp"

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>

namespace debias::sim {
namespace {

constexpr unsigned kInvalid = RTC_INVALID_GEOMETRY_ID;
enum class Kind : std::uint8_t { kTriangles, kCylinders, kSpheres };

void embree_error(void* /*user*/, RTCError code, const char* message) {
  spdlog::error("embree error {}: {}", static_cast<int>(code), message ? message : "");
}

}  // namespace

struct World::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool committed = false;

  std::vector<Material> materials;
  std::map<std::pair<std::uint32_t, bool>, std::uint16_t> material_ids;

  std::vector<float> tri_vertices;         // x y z
  std::vector<std::uint32_t> tri_indices;  // 3 per triangle
  std::vector<std::uint16_t> tri_material;
  std::vector<float> cyl_vertices;  // x y z r, two per cylinder
  std::vector<std::uint16_t> cyl_material;
  std::vector<float> sph_vertices;  // x y z r
  std::vector<std::uint16_t> sph_material;
  std::size_t n_tri = 0, n_cyl = 0, n_sph = 0;

  // geomID -> (kind, per-primitive material ids)
  std::vector<Kind> kinds;
  std::vector<std::vector<std::uint16_t>> prim_material;

  std::uint16_t material_id(const Material& m) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &m.albedo, sizeof bits);
    const auto key = std::make_pair(bits, m.retro);
    if (auto it = material_ids.find(key); it != material_ids.end()) return it->second;
    if (materials.size() >= 65535) throw std::runtime_error("sim::World: too many distinct materials");
    const auto id = static_cast<std::uint16_t>(materials.size());
    materials.push_back(m);
    material_ids.emplace(key, id);
    return id;
  }

  void attach(RTCGeometry g, Kind kind, std::vector<std::uint16_t>&& mats) {
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    if (id >= kinds.size()) {
      kinds.resize(id + 1);
      prim_material.resize(id + 1);
    }
    kinds[id] = kind;
    prim_material[id] = std::move(mats);
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

World::World() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, embree_error, nullptr);
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::add_triangles(std::span<const Eigen::Vector3f> vertices, std::span<const Eigen::Vector3i> triangles,
                          std::span<const Material> materials) {
  if (impl_->committed) throw std::logic_error("sim::World: add after commit");
  if (materials.size() != triangles.size()) throw std::invalid_argument("sim::World: one material per triangle");
  auto& I = *impl_;
  const auto base = static_cast<std::uint32_t>(I.tri_vertices.size() / 3);
  for (const auto& v : vertices) I.tri_vertices.insert(I.tri_vertices.end(), {v.x(), v.y(), v.z()});
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    for (int c = 0; c < 3; ++c) {
      if (t[c] < 0 || static_cast<std::size_t>(t[c]) >= vertices.size())
        throw std::invalid_argument("sim::World: triangle index out of range");
      I.tri_indices.push_back(base + static_cast<std::uint32_t>(t[c]));
    }
    I.tri_material.push_back(I.material_id(materials[i]));
  }
  I.n_tri += triangles.size();
}

void World::add_box(const geometry::Mat4& pose, const Eigen::Vector3d& half, const Material& material) {
  std::array<Eigen::Vector3f, 8> v;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector4d c((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                            (i & 4) ? half.z() : -half.z(), 1.0);
    v[static_cast<std::size_t>(i)] = (pose * c).head<3>().cast<float>();
  }
  // Two triangles per face; the winding does not matter (Embree culls nothing by default).
  static const std::array<Eigen::Vector3i, 12> tris = {
      Eigen::Vector3i(0, 1, 3), Eigen::Vector3i(0, 3, 2), Eigen::Vector3i(4, 6, 7), Eigen::Vector3i(4, 7, 5),
      Eigen::Vector3i(0, 4, 5), Eigen::Vector3i(0, 5, 1), Eigen::Vector3i(2, 3, 7), Eigen::Vector3i(2, 7, 6),
      Eigen::Vector3i(0, 2, 6), Eigen::Vector3i(0, 6, 4), Eigen::Vector3i(1, 5, 7), Eigen::Vector3i(1, 7, 3)};
  const std::array<Material, 12> mats{material, material, material, material, material, material,
                                      material, material, material, material, material, material};
  add_triangles(v, tris, mats);
}

void World::add_plane(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double half,
                      const Material& material) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d a =
      (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
  const Eigen::Vector3d b = n.cross(a);
  const std::array<Eigen::Vector3f, 4> v = {
      (center - half * a - half * b).cast<float>(), (center + half * a - half * b).cast<float>(),
      (center + half * a + half * b).cast<float>(), (center - half * a + half * b).cast<float>()};
  const std::array<Eigen::Vector3i, 2> t = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  const std::array<Material, 2> m{material, material};
  add_triangles(v, t, m);
}

void World::add_cylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& top, double radius,
                         const Material& material) {
  if (impl_->committed) throw std::logic_error("sim::World: add after commit");
  auto& I = *impl_;
  const auto r = static_cast<float>(radius);
  I.cyl_vertices.insert(I.cyl_vertices.end(),
                        {static_cast<float>(base.x()), static_cast<float>(base.y()), static_cast<float>(base.z()), r,
                         static_cast<float>(top.x()), static_cast<float>(top.y()), static_cast<float>(top.z()), r});
  I.cyl_material.push_back(I.material_id(material));
  ++I.n_cyl;
}

void World::add_sphere(const Eigen::Vector3d& center, double radius, const Material& material) {
  if (impl_->committed) throw std::logic_error("sim::World: add after commit");
  auto& I = *impl_;
  I.sph_vertices.insert(I.sph_vertices.end(), {static_cast<float>(center.x()), static_cast<float>(center.y()),
                                               static_cast<float>(center.z()), static_cast<float>(radius)});
  I.sph_material.push_back(I.material_id(material));
  ++I.n_sph;
}

void World::commit() {
  auto& I = *impl_;
  if (I.committed) return;
  I.scene = rtcNewScene(I.device);
  // Robust traversal: rays must not slip through the shared edges of the ground mesh.
  rtcSetSceneFlags(I.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(I.scene, RTC_BUILD_QUALITY_MEDIUM);
  if (I.n_tri > 0) {
    RTCGeometry g = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t nv = I.tri_vertices.size() / 3;
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    std::copy(I.tri_vertices.begin(), I.tri_vertices.end(), vb);
    auto* ib = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), I.n_tri));
    std::copy(I.tri_indices.begin(), I.tri_indices.end(), ib);
    I.attach(g, Kind::kTriangles, std::move(I.tri_material));
  }
  if (I.n_cyl > 0) {
    RTCGeometry g = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_CONE_LINEAR_CURVE);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 2 * I.n_cyl));
    std::copy(I.cyl_vertices.begin(), I.cyl_vertices.end(), vb);
    auto* ib = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(std::uint32_t), I.n_cyl));
    // Each cylinder is a lone segment: no neighbours, so Embree closes both ends with caps.
    auto* fb = static_cast<std::uint8_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_FLAGS, 0, RTC_FORMAT_UCHAR, sizeof(std::uint8_t), I.n_cyl));
    for (std::size_t i = 0; i < I.n_cyl; ++i) {
      ib[i] = static_cast<std::uint32_t>(2 * i);
      fb[i] = 0;
    }
    I.attach(g, Kind::kCylinders, std::move(I.cyl_material));
  }
  if (I.n_sph > 0) {
    RTCGeometry g = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), I.n_sph));
    std::copy(I.sph_vertices.begin(), I.sph_vertices.end(), vb);
    I.attach(g, Kind::kSpheres, std::move(I.sph_material));
  }
  rtcCommitScene(I.scene);
  I.committed = true;
  // The copies live in Embree's buffers now.
  I.tri_vertices = {};
  I.tri_indices = {};
  I.cyl_vertices = {};
  I.sph_vertices = {};
}

bool World::committed() const { return impl_->committed; }
std::size_t World::triangle_count() const { return impl_->n_tri; }
std::size_t World::cylinder_count() const { return impl_->n_cyl; }
std::size_t World::sphere_count() const { return impl_->n_sph; }

void World::cast(std::span<const Ray> rays, std::span<Hit> hits) const {
  const auto& I = *impl_;
  if (!I.committed) throw std::logic_error("sim::World: cast before commit");
  if (hits.size() < rays.size()) throw std::invalid_argument("sim::World::cast: hits too short");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (std::size_t b = 0; b < rays.size(); b += 16) {
    const std::size_t n = std::min<std::size_t>(16, rays.size() - b);
    for (std::size_t j = 0; j < 16; ++j) {
      const Ray& r = rays[b + std::min(j, n - 1)];
      valid[j] = j < n ? -1 : 0;
      rh.ray.org_x[j] = r.origin.x();
      rh.ray.org_y[j] = r.origin.y();
      rh.ray.org_z[j] = r.origin.z();
      rh.ray.dir_x[j] = r.dir.x();
      rh.ray.dir_y[j] = r.dir.y();
      rh.ray.dir_z[j] = r.dir.z();
      rh.ray.tnear[j] = 0.0f;
      rh.ray.tfar[j] = r.tmax;
      rh.ray.time[j] = 0.0f;
      rh.ray.mask[j] = 0xFFFFFFFFu;
      rh.ray.id[j] = static_cast<unsigned>(j);
      rh.ray.flags[j] = 0;
      rh.hit.geomID[j] = kInvalid;
      rh.hit.instID[0][j] = kInvalid;
    }
    rtcIntersect16(valid, I.scene, &ctx, &rh);
    for (std::size_t j = 0; j < n; ++j) {
      Hit& h = hits[b + j];
      const unsigned g = rh.hit.geomID[j];
      if (g == kInvalid) {
        h = Hit{};
        continue;
      }
      const Eigen::Vector3f ng(rh.hit.Ng_x[j], rh.hit.Ng_y[j], rh.hit.Ng_z[j]);
      const float len = ng.norm();
      h.t = rh.ray.tfar[j];
      h.cos_incidence = len > 0.0f ? std::min(1.0f, std::abs(ng.dot(rays[b + j].dir)) / len) : 1.0f;
      h.material = I.materials[I.prim_material[g][rh.hit.primID[j]]];
      h.valid = true;
    }
  }
}

}  // namespace debias::sim
