#include "debias/sim/sensor.hpp"

#include <numbers>

#include "debias/base/error.hpp"
#include "rng.hpp"

namespace debias::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<double> linspace_deg(double from, double to, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back((from + (to - from) * i / (n - 1)) * kDeg);
  return v;
}

}  // namespace

const base::EnumNames<SensorModel>& sensor_model_names() {
  static const base::EnumNames<SensorModel> n{
      {{SensorModel::kHdl64, {"hdl64"}}, {SensorModel::kHdl32, {"hdl32"}}, {SensorModel::kVlp16, {"vlp16"}}}};
  return n;
}
SensorModel parse_sensor_model(const std::string& name) { return sensor_model_names().parse(name, "sensor model"); }
std::string to_string(SensorModel model) { return sensor_model_names().to(model); }

const base::EnumNames<FootprintCombine>& footprint_combine_names() {
  static const base::EnumNames<FootprintCombine> n{{{FootprintCombine::kLeadingEdge, {"leading_edge", "leading-edge"}},
                                                    {FootprintCombine::kMean, {"mean"}},
                                                    {FootprintCombine::kFirst, {"first"}},
                                                    {FootprintCombine::kStrongest, {"strongest"}}}};
  return n;
}
FootprintCombine parse_footprint_combine(const std::string& name) {
  return footprint_combine_names().parse(name, "footprint combine");
}

BiasConfig BiasConfig::all() {
  BiasConfig b;
  b.calibration.enabled = true;
  b.footprint.enabled = true;
  b.range_walk.enabled = true;
  b.motion.enabled = true;
  return b;
}

LaserTable laser_table(const SensorConfig& sensor) {
  LaserTable t;
  switch (sensor.model) {
    case SensorModel::kHdl64: {
      t.elevation_rad = linspace_deg(2.0, -8.33, 32);
      const auto lower = linspace_deg(-8.83, -24.8, 32);
      t.elevation_rad.insert(t.elevation_rad.end(), lower.begin(), lower.end());
      t.azimuth_steps = 2000;
      break;
    }
    case SensorModel::kHdl32:
      t.elevation_rad = linspace_deg(10.67, -30.67, 32);
      t.azimuth_steps = 1800;
      break;
    case SensorModel::kVlp16:
      t.elevation_rad = linspace_deg(15.0, -15.0, 16);
      t.azimuth_steps = 1800;
      break;
  }
  if (sensor.azimuth_steps > 0) t.azimuth_steps = sensor.azimuth_steps;
  return t;
}

LaserCalibration draw_calibration(int lasers, const CalibrationBias& bias, std::uint64_t seed) {
  LaserCalibration c;
  const auto n = static_cast<std::size_t>(lasers);
  c.d_elevation_rad.assign(n, 0.0);
  c.d_azimuth_rad.assign(n, 0.0);
  c.d_range.assign(n, 0.0);
  if (!bias.enabled) return c;
  // One stream for the whole sensor so the draws do not depend on any frame.
  rng::Stream s(rng::hash(seed, 0xCA11B8A7EULL));
  for (std::size_t l = 0; l < n; ++l) {
    c.d_elevation_rad[l] = bias.elevation_sigma_deg * kDeg * s.normal();
    c.d_range[l] = bias.range_sigma * s.normal();
    c.d_azimuth_rad[l] = bias.azimuth_sigma_deg * kDeg * s.normal();
  }
  return c;
}

}  // namespace debias::sim
