#pragma once
// Configuration of the lidar simulator: one plain struct a job file fills (the pipeline maps the
// YAML `sim:` block field by field onto SimConfig). Units: metres, degrees, seconds unless named.
// Every bias source has its own struct with an `enabled` flag; all off gives an ideal sensor whose
// only error is zero-mean Gaussian range noise (and random dropouts), so any odometry bias seen on
// such data comes from the scene geometry alone.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "debias/base/enum_names.hpp"

namespace debias::sim {

/// Which Velodyne model to imitate (laser elevation table, default azimuth count).
enum class SensorModel { kHdl64, kHdl32, kVlp16 };

const base::EnumNames<SensorModel>& sensor_model_names();
/// Parses a spelling of sensor_model_names() (throws debias::InputError otherwise).
SensorModel parse_sensor_model(const std::string& name);
std::string to_string(SensorModel model);

/// The sensor without bias: geometry, noise, dropouts, reflectance model.
struct SensorConfig {
  SensorModel model = SensorModel::kHdl64;
  /// Firings per revolution per laser; 0 = model default (HDL-64E: 2000, which gives ~120k
  /// returns a frame in a street scene, as in KITTI; HDL-32E: 1800; VLP-16: 1800).
  int azimuth_steps = 0;
  double rate_hz = 10.0;               ///< revolutions per second (KITTI: 10 Hz)
  double min_range = 2.0;              ///< returns closer than this are discarded [m]
  double max_range = 120.0;            ///< HDL-64E nominal maximum range [m]
  double range_noise_sigma = 0.02;     ///< zero-mean Gaussian range noise [m] (HDL-64E spec: < 2 cm)
  double dropout_probability = 0.005;  ///< random loss of a return, independent of the scene
  /// A return whose received intensity (see reflectance model) is below this is lost, which is
  /// why dark surfaces far away and grazing hits thin out as on the real sensor.
  double min_intensity = 0.004;
  /// Received intensity I = albedo * (cos_weight * cos(incidence) + 1 - cos_weight) *
  /// exp(-range / range_attenuation) (retro-reflective materials ignore incidence). Reflectance
  /// as written = reflectance_gain * I, clamped to [0, 1] and quantized to 1/100 like the KITTI
  /// release; the gain maps physical albedo onto the HDL-64E's calibrated intensity scale
  /// (chosen so the median matches the KITTI snippets, see results/sim-vs-real.md).
  double cos_weight = 0.6;
  double reflectance_gain = 2.4;
  double range_attenuation = 150.0;  ///< [m]
};

/// Per-laser calibration error, drawn once per sensor from the seed: the beam leaves at
/// elevation (theta_l + d_theta_l) but the point is reported along theta_l, and the measured
/// range is r + d_r_l. Sizes as reported for factory-calibrated HDL-64E units
/// (elevation ~0.1-0.2 deg, range offset ~1-2 cm per laser).
struct CalibrationBias {
  bool enabled = false;
  double elevation_sigma_deg = 0.15;
  double range_sigma = 0.015;      ///< [m]
  double azimuth_sigma_deg = 0.0;  ///< per-laser azimuth offset (off by default)
};

/// How the returns of the sub-rays in one footprint become one reported range.
enum class FootprintCombine {
  /// Leading-edge (constant-fraction) detection: sub-ray returns sorted by range, the range where
  /// their cumulative energy reaches `leading_edge_fraction` of the total (linear in between).
  /// A pulse stretched by a grazing surface or split by a depth edge fires early.
  kLeadingEdge,
  kMean,      ///< energy-weighted mean range (centroid of the pulse: mixed pixels at depth edges)
  kFirst,     ///< nearest sub-ray above threshold (leading edge detection)
  kStrongest  ///< range of the sub-ray with the most returned energy (Velodyne "strongest")
};
/// "leading-edge" is the older spelling (of `debias simulate --footprint-combine`), still read.
const base::EnumNames<FootprintCombine>& footprint_combine_names();
FootprintCombine parse_footprint_combine(const std::string& name);

/// Beam divergence: the beam is a cone of full angle `divergence_mrad`; it is sampled by a
/// central ray plus `rings` rings of `rays_per_ring` sub-rays (Gaussian-weighted energy). The
/// reported point lies along the nominal beam axis at the combined range, so a footprint spread
/// over a grazing ground plane or over a depth edge yields a biased range.
struct FootprintBias {
  bool enabled = false;
  double divergence_mrad = 3.0;
  int rings = 1;
  int rays_per_ring = 6;
  FootprintCombine combine = FootprintCombine::kLeadingEdge;
  double leading_edge_fraction = 0.3;
};

/// Reflectance-dependent range walk of a threshold detector: weak returns rise later, so the
/// measured range grows by walk_m * (1 - intensity)^exponent.
struct RangeWalkBias {
  bool enabled = false;
  double walk_m = 0.04;  ///< [m] at zero intensity
  double exponent = 2.0;
};

/// Motion distortion: each firing happens at its own time along the sweep (the sensor rotates
/// clockwise seen from above; the frame time stamp is when the sensor looks forward, so point
/// times are in [-period/2, +period/2)), with the pose interpolated geodesically between frames.
/// Off: every ray of frame k starts from T_w_s(k) (an instantaneous sweep).
struct MotionDistortion {
  bool enabled = false;
};

struct BiasConfig {
  CalibrationBias calibration;
  FootprintBias footprint;
  RangeWalkBias range_walk;
  MotionDistortion motion;
  /// Turns every source on (the default sizes) or off.
  static BiasConfig all();
  static BiasConfig none() { return {}; }
};

/// What the world around the trajectory is made of. Every kind but kStreet is opt-in and exists
/// to study degenerate geometry, where some direction of motion is barely observable.
enum class Scene {
  kStreet,     ///< districts drawn per cell: urban, residential, open, highway (the default)
  kTunnel,     ///< smooth walls and a flat ceiling along the whole track, nothing else: motion
               ///< along the tunnel axis is constrained only by the gentle terrain of the floor
  kOpenField,  ///< open land everywhere (sparse trees and fences, scaled by density; density 0
               ///< leaves bare undulating ground)
  kHighway     ///< highway everywhere: wide road, guard rails, noise walls, few poles
};
const base::EnumNames<Scene>& scene_names();
/// Parses a spelling of scene_names() (throws debias::InputError otherwise).
Scene parse_scene(const std::string& name);
std::string to_string(Scene scene);

/// The procedural world built around the trajectory.
struct WorldConfig {
  Scene scene = Scene::kStreet;
  double sensor_height = 1.73;       ///< velodyne above the road [m] (KITTI car)
  double road_half_width = 4.5;      ///< kept free of objects [m]
  double crown_slope = 0.02;         ///< road cross-slope, falling off both sides of the centre
  double curb_height = 0.12;         ///< sidewalk above the road edge [m]
  double sidewalk_width = 3.0;       ///< [m]
  double ground_fine_extent = 24.0;  ///< half-width of the 0.5 m ground grid around the path [m]
  double ground_extent = 90.0;       ///< half-width of the coarse terrain around the path [m]
  double district_size = 160.0;      ///< size of the cells that pick urban/residential/open/highway
  double object_cell = 8.0;          ///< cell of the spatial hash that places objects [m]
  double density = 1.0;              ///< scales object counts
  double tunnel_height = 5.0;        ///< ceiling above the road centre [m] (Scene::kTunnel)
  double tunnel_walkway = 1.0;       ///< raised walkway between road edge and wall [m] (Scene::kTunnel)
};

/// Everything the simulator needs besides the trajectory.
struct SimConfig {
  std::uint64_t seed = 1;
  /// Seed of the procedural world only (the sensor's calibration and noise keep `seed`); unset
  /// means `seed`. Every trajectory starts at the world origin, so sequences simulated with one
  /// world seed all begin in the same district: give each its own (sequence_world_seed) to see
  /// different places.
  std::optional<std::uint64_t> world_seed;
  SensorConfig sensor;
  BiasConfig biases;
  WorldConfig world;
  /// Output in the sensor frame at the frame time (like the KITTI release, exact deskew with
  /// the true trajectory) instead of each point in the sensor frame at its own time (raw).
  bool deskew = false;
};

/// A world seed of its own for a named sequence: the seed mixed with a hash of the name, so the
/// same (seed, name) always gives the same world and different names give different districts.
std::uint64_t sequence_world_seed(std::uint64_t seed, std::string_view name);

}  // namespace debias::sim
