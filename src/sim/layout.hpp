#pragma once
// The street layout shared by the ground and the object generators: district type per cell and
// the cross-section (road, curb, sidewalk, terrain) as a function of world position.
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "debias/sim/config.hpp"
#include "debias/sim/world.hpp"
#include "path_index.hpp"

namespace debias::sim {

enum class District : std::uint8_t { kUrban, kResidential, kOpen, kHighway, kTunnel };

enum class Surface : std::uint8_t { kRoad, kLaneMark, kCurb, kSidewalk, kTerrain };

struct GroundSample {
  double z = 0.0;
  Surface surface = Surface::kTerrain;
  PathIndex::Nearest nearest;
};

class Layout {
 public:
  Layout(const WorldConfig& config, const PathIndex& index, std::uint64_t seed);

  [[nodiscard]] District district(const Eigen::Vector2d& p) const;
  [[nodiscard]] double road_half(District d) const;
  [[nodiscard]] double sidewalk(District d) const;
  /// Ground under (x, y), or nothing farther than ground_extent from the track.
  [[nodiscard]] std::optional<GroundSample> ground(const Eigen::Vector2d& p, double max_dist) const;
  [[nodiscard]] double ground_z(const Eigen::Vector2d& p) const;
  [[nodiscard]] static Material material(Surface s, District d);
  [[nodiscard]] const WorldConfig& config() const { return config_; }
  [[nodiscard]] const PathIndex& index() const { return index_; }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  /// Half-width of the lane around the track that no object may enter.
  static constexpr double kFreeHalf = 2.3;

 private:
  [[nodiscard]] double terrain_noise(const Eigen::Vector2d& p) const;
  WorldConfig config_;
  const PathIndex& index_;
  std::uint64_t seed_;
};

void add_ground(World& world, const Layout& layout);
void add_objects(World& world, const Layout& layout);
/// Walls and ceiling along the whole (extended) track, for Scene::kTunnel.
void add_tunnel(World& world, const Layout& layout);

}  // namespace debias::sim
