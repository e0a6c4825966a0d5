// Scene kinds and per-sequence world seeds.
#include "debias/base/error.hpp"
#include "debias/sim/config.hpp"
#include "rng.hpp"

namespace debias::sim {

const base::EnumNames<Scene>& scene_names() {
  static const base::EnumNames<Scene> n{{{Scene::kStreet, {"street"}},
                                         {Scene::kTunnel, {"tunnel"}},
                                         {Scene::kOpenField, {"open_field"}},
                                         {Scene::kHighway, {"highway"}}}};
  return n;
}
Scene parse_scene(const std::string& name) { return scene_names().parse(name, "scene"); }
std::string to_string(Scene scene) { return scene_names().to(scene); }

std::uint64_t sequence_world_seed(std::uint64_t seed, std::string_view name) {
  // FNV-1a of the name: stable across platforms and library versions, unlike std::hash.
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return rng::hash(seed, 0x5E0E1D5ULL, h);
}

}  // namespace debias::sim
