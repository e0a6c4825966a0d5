#include "debias/sim/simulator.hpp"

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "debias/base/error.hpp"
#include "debias/sim/world_gen.hpp"
#include "rng.hpp"

namespace debias::sim {
namespace {

using geometry::Mat4;
using geometry::Vec6;

constexpr int kColumnsPerTask = 16;

struct SubRay {
  double a, b;  // angular offsets [rad] along the horizontal and vertical beam axes
  double weight;
};

std::vector<SubRay> footprint(const FootprintBias& f) {
  if (!f.enabled) return {{0.0, 0.0, 1.0}};
  const double R = 0.5e-3 * f.divergence_mrad;  // cone half angle
  std::vector<SubRay> s{{0.0, 0.0, 1.0}};
  const int rings = std::max(1, f.rings), per = std::max(3, f.rays_per_ring);
  for (int k = 1; k <= rings; ++k) {
    const double rho = R * k / rings;
    // Gaussian beam profile: radius R is the 1/e^2 intensity contour. The weight also carries the
    // area each ring sample stands for (its circumference share), so the centre is not overcounted.
    const double w = std::exp(-2.0 * (rho / R) * (rho / R)) * (2.0 * k) / per;
    for (int j = 0; j < per; ++j) {
      const double a = 2.0 * std::numbers::pi * (j + 0.5 * (k % 2)) / per;
      s.push_back({rho * std::cos(a), rho * std::sin(a), w});
    }
  }
  return s;
}

double intensity(const Hit& h, const SensorConfig& S) {
  const double cosw = h.material.retro ? 1.0 : S.cos_weight * h.cos_incidence + (1.0 - S.cos_weight);
  return h.material.albedo * cosw * std::exp(-h.t / S.range_attenuation);
}

// Range at which the cumulative energy of the range-sorted sub-ray returns reaches `target`.
// `energy[j]` is sub-ray j's returned energy (0 for a miss), computed once by the caller.
double leading_edge(const std::vector<Hit>& hits, const double* energy, std::size_t base, std::size_t nsub,
                    double target) {
  std::array<std::pair<double, double>, 64> re;  // (range, energy); only the first m are set
  std::size_t m = 0;
  for (std::size_t j = 0; j < nsub && m < re.size(); ++j) {
    const Hit& h = hits[base + j];
    if (h.valid) re[m++] = {h.t, energy[j]};
  }
  std::sort(re.begin(), re.begin() + static_cast<std::ptrdiff_t>(m));
  double c = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    if (c + re[i].second >= target) {
      if (i == 0) return re[0].first;
      return re[i - 1].first + (re[i].first - re[i - 1].first) * (target - c) / re[i].second;
    }
    c += re[i].second;
  }
  return re[m - 1].first;
}

Eigen::Vector3d beam(double elevation, double azimuth) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

void check_inputs(const geometry::Trajectory& T, const std::vector<double>& times) {
  if (T.empty()) throw InputError("simulator: empty trajectory");
  if (times.size() != T.size())
    throw InputError("simulator: " + std::to_string(times.size()) + " time stamps for " + std::to_string(T.size()) +
                     " poses");
  for (std::size_t k = 1; k < times.size(); ++k)
    if (!(times[k] > times[k - 1]))
      throw InputError("simulator: time stamps not increasing at frame " + std::to_string(k));
}

}  // namespace

Simulator::Simulator(const SimConfig& config, geometry::Trajectory T_w_s, std::vector<double> times)
    : config_(config), T_w_s_(std::move(T_w_s)), times_(std::move(times)) {
  check_inputs(T_w_s_, times_);
  const auto t0 = std::chrono::steady_clock::now();
  world_ =
      std::make_shared<const World>(generate_world(config_.world, T_w_s_, config_.world_seed.value_or(config_.seed)));
  spdlog::info("sim world: {} triangles, {} cylinders, {} spheres ({:.1f} s)", world_->triangle_count(),
               world_->cylinder_count(), world_->sphere_count(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  init_beams();
}

Simulator::Simulator(const SimConfig& config, geometry::Trajectory T_w_s, std::vector<double> times,
                     std::shared_ptr<const World> world)
    : config_(config), T_w_s_(std::move(T_w_s)), times_(std::move(times)), world_(std::move(world)) {
  check_inputs(T_w_s_, times_);
  if (!world_ || !world_->committed()) throw std::invalid_argument("simulator: world must be committed");
  init_beams();
}

void Simulator::init_beams() {
  table_ = laser_table(config_.sensor);
  calib_ = draw_calibration(table_.lasers(), config_.biases.calibration, config_.seed);
  // Beam directions in the sensor frame are the same every frame: tabulate them once.
  const std::vector<SubRay> subs = footprint(config_.biases.footprint);
  const int L = table_.lasers(), N = table_.azimuth_steps;
  true_dirs_.clear();
  nominal_dirs_.clear();
  true_dirs_.reserve(static_cast<std::size_t>(L * N) * subs.size());
  nominal_dirs_.reserve(static_cast<std::size_t>(L * N));
  for (int c = 0; c < N; ++c) {
    const double phi = std::numbers::pi - 2.0 * std::numbers::pi * c / N;
    for (int l = 0; l < L; ++l) {
      const auto ul = static_cast<std::size_t>(l);
      nominal_dirs_.push_back(beam(table_.elevation_rad[ul], phi).cast<float>());
      const double el = table_.elevation_rad[ul] + calib_.d_elevation_rad[ul];
      const double az = phi + calib_.d_azimuth_rad[ul];
      const Eigen::Vector3d d = beam(el, az);
      const Eigen::Vector3d u(-std::sin(az), std::cos(az), 0.0);
      const Eigen::Vector3d v = beam(el + std::numbers::pi / 2, az);
      for (const auto& sr : subs) true_dirs_.push_back((d + sr.a * u + sr.b * v).normalized().cast<float>());
    }
  }
}

Mat4 Simulator::pose_at(double t) const {
  const std::size_t n = times_.size();
  if (n == 1) return T_w_s_[0];
  auto it = std::upper_bound(times_.begin(), times_.end(), t);
  std::size_t i = it == times_.begin() ? 0 : static_cast<std::size_t>(it - times_.begin()) - 1;
  i = std::min(i, n - 2);
  const double alpha = (t - times_[i]) / (times_[i + 1] - times_[i]);
  return geometry::interpolate(T_w_s_[i], T_w_s_[i + 1], alpha);
}

io::Scan Simulator::frame(std::size_t k) const { return frame_detailed(k).scan; }

namespace {

/// One beam's return: the range the detector reports from its footprint, and the intensity.
struct BeamReturn {
  double range = 0.0, intensity = 0.0;
};

// The energy-weighted combination of the footprint's sub-rays hits[base, base + nsub): nullopt
// when too little comes back. `energy` is scratch space of nsub values.
std::optional<BeamReturn> combine_footprint(const std::vector<Hit>& hits, std::size_t base,
                                            const std::vector<SubRay>& subs, double weight_sum, const SensorConfig& S,
                                            const FootprintBias& F, std::vector<double>& energy) {
  const std::size_t nsub = subs.size();
  double e_sum = 0.0, er_sum = 0.0, best_e = -1.0, best_r = 0.0, first_r = 1e30;
  for (std::size_t j = 0; j < nsub; ++j) {
    const Hit& h = hits[base + j];
    energy[j] = 0.0;
    if (!h.valid) continue;
    const double I = intensity(h, S);
    const double e = subs[j].weight * I;
    energy[j] = e;
    e_sum += e;
    er_sum += e * h.t;
    if (e > best_e) best_e = e, best_r = h.t;
    if (e / weight_sum >= S.min_intensity) first_r = std::min(first_r, static_cast<double>(h.t));
  }
  const double I = e_sum / weight_sum;
  if (e_sum <= 0.0 || I < S.min_intensity) return std::nullopt;
  double range = er_sum / e_sum;
  if (F.enabled && F.combine == FootprintCombine::kLeadingEdge)
    range = leading_edge(hits, energy.data(), base, nsub, F.leading_edge_fraction * e_sum);
  if (F.enabled && F.combine == FootprintCombine::kStrongest) range = best_r;
  if (F.enabled && F.combine == FootprintCombine::kFirst) {
    if (first_r > 1e29) return std::nullopt;
    range = first_r;
  }
  return BeamReturn{range, I};
}

}  // namespace

// Motion over the sweep: T(tau) = exp((tau / dt) xi) T_k with xi the twist of the frame
// interval tau falls in (the end intervals extend the sweep beyond the trajectory).
struct Simulator::SweepMotion {
  Mat4 Tk;
  bool enabled = false;
  Vec6 xi_prev = Vec6::Zero(), xi_next = Vec6::Zero();
  double dt_prev = 0.0, dt_next = 0.0;

  SweepMotion(const geometry::Trajectory& T, const std::vector<double>& times, std::size_t k, double period,
              bool motion)
      : Tk(T[k]), enabled(motion), dt_prev(period), dt_next(period) {
    if (!motion || T.size() < 2) return;
    if (k > 0) {
      xi_prev = geometry::se3_log(Tk * geometry::se3_inverse(T[k - 1]));
      dt_prev = times[k] - times[k - 1];
    }
    if (k + 1 < T.size()) {
      xi_next = geometry::se3_log(T[k + 1] * geometry::se3_inverse(Tk));
      dt_next = times[k + 1] - times[k];
    }
    if (k == 0) xi_prev = xi_next, dt_prev = dt_next;
    if (k + 1 == T.size()) xi_next = xi_prev, dt_next = dt_prev;
  }
  /// The sensor pose tau seconds after the frame's stamp.
  [[nodiscard]] Mat4 at(double tau) const {
    if (!enabled) return Tk;
    return tau < 0 ? geometry::se3_exp((tau / dt_prev) * xi_prev) * Tk
                   : geometry::se3_exp((tau / dt_next) * xi_next) * Tk;
  }
};

/// Per slot (laser-major, [laser][column]) of a frame: the point, its time and whether it exists.
struct Simulator::Slots {
  std::vector<io::PointXYZI> points;
  std::vector<float> time;
  std::vector<std::uint8_t> ok;
  explicit Slots(std::size_t n) : points(n), time(n, 0.0f), ok(n, 0) {}
};

std::optional<double> Simulator::measured_range(std::size_t k, int laser, int column, double range,
                                                double intensity) const {
  const auto& S = config_.sensor;
  const auto& B = config_.biases;
  const int N = table_.azimuth_steps;
  // One stream per frame and slot: the same draws whichever thread simulates the column.
  rng::Stream rs(rng::hash(
      config_.seed, 0x5CA7ULL, k,
      static_cast<std::uint64_t>(laser) * static_cast<std::uint64_t>(N) + static_cast<std::uint64_t>(column)));
  if (rs.chance(S.dropout_probability)) return std::nullopt;
  const double noise = S.range_noise_sigma * rs.normal();
  range += calib_.d_range[static_cast<std::size_t>(laser)] + noise;
  if (B.range_walk.enabled)
    range += B.range_walk.walk_m * std::pow(1.0 - std::min(1.0, intensity), B.range_walk.exponent);
  if (range < S.min_range || range > S.max_range) return std::nullopt;
  return range;
}

void Simulator::simulate_columns(std::size_t k, int c0, int c1, const SweepMotion& sweep, Slots& slots) const {
  const auto& S = config_.sensor;
  const int L = table_.lasers(), N = table_.azimuth_steps;
  const double period = 1.0 / S.rate_hz;
  const bool deskew = config_.deskew && sweep.enabled;
  const std::vector<SubRay> subs = footprint(config_.biases.footprint);
  const std::size_t nsub = subs.size();
  double weight_sum = 0.0;
  for (const auto& s : subs) weight_sum += s.weight;
  const float tmax = static_cast<float>(S.max_range + 5.0);
  const int nc = c1 - c0;
  std::vector<Ray> rays(static_cast<std::size_t>(nc * L) * nsub);
  std::vector<Hit> hits(rays.size());
  std::vector<Mat4> Mc(static_cast<std::size_t>(nc));
  std::vector<double> tau(static_cast<std::size_t>(nc));
  std::vector<double> energy(nsub);
  for (int ci = 0; ci < nc; ++ci) {
    const int c = c0 + ci;
    const double t = (static_cast<double>(c) / N - 0.5) * period;
    tau[static_cast<std::size_t>(ci)] = sweep.enabled ? t : 0.0;
    const Mat4 T = sweep.at(t);
    if (deskew) Mc[static_cast<std::size_t>(ci)] = geometry::se3_inverse(sweep.Tk) * T;
    const Eigen::Matrix3f R = T.block<3, 3>(0, 0).cast<float>();
    const Eigen::Vector3f o = T.block<3, 1>(0, 3).cast<float>();
    const std::size_t first = static_cast<std::size_t>(c) * static_cast<std::size_t>(L) * nsub;
    for (std::size_t q = 0; q < static_cast<std::size_t>(L) * nsub; ++q) {
      Ray& ray = rays[static_cast<std::size_t>(ci * L) * nsub + q];
      ray.origin = o;
      ray.dir = R * true_dirs_[first + q];
      ray.tmax = tmax;
    }
  }
  world_->cast(rays, hits);
  for (int ci = 0; ci < nc; ++ci) {
    const int c = c0 + ci;
    for (int l = 0; l < L; ++l) {
      const std::size_t base = static_cast<std::size_t>(ci * L + l) * nsub;
      const auto ret = combine_footprint(hits, base, subs, weight_sum, S, config_.biases.footprint, energy);
      if (!ret) continue;
      const auto range = measured_range(k, l, c, ret->range, ret->intensity);
      if (!range) continue;
      Eigen::Vector3d p = *range * nominal_dirs_[static_cast<std::size_t>(c * L + l)].cast<double>();
      if (deskew)
        p = Mc[static_cast<std::size_t>(ci)].block<3, 3>(0, 0) * p + Mc[static_cast<std::size_t>(ci)].block<3, 1>(0, 3);
      const std::size_t slot = static_cast<std::size_t>(l) * static_cast<std::size_t>(N) + static_cast<std::size_t>(c);
      const float refl =
          static_cast<float>(std::round(std::clamp(S.reflectance_gain * ret->intensity, 0.0, 1.0) * 100.0) / 100.0);
      slots.points[slot] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), refl};
      slots.time[slot] = static_cast<float>(tau[static_cast<std::size_t>(ci)]);
      slots.ok[slot] = 1;
    }
  }
}

SimFrame Simulator::frame_detailed(std::size_t k) const {
  if (k >= size()) throw std::out_of_range("simulator: frame " + std::to_string(k) + " of " + std::to_string(size()));
  const int L = table_.lasers(), N = table_.azimuth_steps;
  const SweepMotion sweep(T_w_s_, times_, k, 1.0 / config_.sensor.rate_hz, config_.biases.motion.enabled);
  const std::size_t n = static_cast<std::size_t>(L) * static_cast<std::size_t>(N);
  Slots slots(n);
  tbb::parallel_for(tbb::blocked_range<int>(0, N, kColumnsPerTask),
                    [&](const tbb::blocked_range<int>& r) { simulate_columns(k, r.begin(), r.end(), sweep, slots); });

  SimFrame out;
  const std::size_t n_ok = static_cast<std::size_t>(std::count(slots.ok.begin(), slots.ok.end(), std::uint8_t{1}));
  out.scan.points.reserve(n_ok);
  out.laser.reserve(n_ok);
  out.column.reserve(n_ok);
  const bool times = writes_point_times();
  if (times) out.scan.times.reserve(n_ok);
  for (std::size_t s = 0; s < n; ++s) {
    if (!slots.ok[s]) continue;
    out.scan.points.push_back(slots.points[s]);
    out.laser.push_back(static_cast<std::uint16_t>(s / static_cast<std::size_t>(N)));
    out.column.push_back(static_cast<std::uint32_t>(s % static_cast<std::size_t>(N)));
    if (times) out.scan.times.push_back(slots.time[s]);
  }
  return out;
}

}  // namespace debias::sim
