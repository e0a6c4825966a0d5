// Scene kinds and per-sequence world seeds.
#include "debias/base/error.hpp"
#include "debias/sim/config.hpp"
#include "rng.hpp"

namespace debias::sim {

Scene parse_scene(const std::string& name) {
  if (name == "street") return Scene::kStreet;
  if (name == "tunnel") return Scene::kTunnel;
  if (name == "open_field") return Scene::kOpenField;
  if (name == "highway") return Scene::kHighway;
  throw InputError("unknown scene '" + name + "' (expected street, tunnel, open_field or highway)");
}

const char* to_string(Scene scene) {
  switch (scene) {
    case Scene::kStreet:
      return "street";
    case Scene::kTunnel:
      return "tunnel";
    case Scene::kOpenField:
      return "open_field";
    case Scene::kHighway:
      return "highway";
  }
  return "?";
}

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
