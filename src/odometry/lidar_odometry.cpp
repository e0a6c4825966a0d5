#include "debias/odometry/lidar_odometry.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>

namespace debias::odometry {

using namespace geometry;
namespace {

// Marginal information of x_k from the window information over [x_{k-1}, x_k] (Schur complement).
Mat12 marginal_of_current(const Mat24& H) {
  const Mat12 Hpp = H.topLeftCorner<12, 12>();
  const Mat12 Hpc = H.topRightCorner<12, 12>();
  const Mat12 Hcc = H.bottomRightCorner<12, 12>();
  Mat12 L = Hcc - Hpc.transpose() * Hpp.ldlt().solve(Hpc);
  L = 0.5 * (L + L.transpose());
  // Keep it positive definite (unobservable directions get a negligible floor).
  L.diagonal().array() += 1e-9 * (1.0 + L.diagonal().array().abs());
  return L;
}

// KISS-ICP's model error: how far the registered pose deviated from the prediction, as a
// displacement at max_range.
double model_error(const Mat4& delta, double max_range) {
  const double angle = rotation_angle(delta);
  return delta.topRightCorner<3, 1>().norm() + 2.0 * max_range * std::sin(0.5 * angle);
}

// FrameResult::degeneracy. The rotation is marginalised because a rotation about a far point
// moves the scan like a translation: what counts is what the rotation cannot take up.
double relative_degeneracy(const Mat6& H) {
  const Mat3 Htt = H.topLeftCorner<3, 3>();
  const double trace = Htt.trace();
  if (!(trace > 0.0) || !H.allFinite()) return 0.0;
  const Mat3 Hrr = H.bottomRightCorner<3, 3>();
  const Mat3 Htr = H.topRightCorner<3, 3>();
  const Eigen::LDLT<Mat3> ldlt(Hrr);
  Mat3 S = ldlt.info() == Eigen::Success ? Mat3(Htt - Htr * ldlt.solve(Htr.transpose())) : Htt;
  S = 0.5 * (S + S.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(S, Eigen::EigenvaluesOnly);
  return std::max(0.0, eig.eigenvalues()(0)) / trace;
}

// A frame can be suspect for several reasons; keep them all.
// The caller logs FrameResult::warning once, with the sequence it belongs to.
void add_warning(FrameResult& out, const std::string& text) {
  spdlog::debug("odometry: {}", text);
  out.warning = out.warning.empty() ? text : out.warning + "; " + text;
}

}  // namespace

LidarOdometry::LidarOdometry(const OdometryConfig& config)
    : config_(config),
      map_(config.voxel_size, config.max_points_per_voxel, config.min_point_distance),
      threshold_(config.initial_threshold, config.min_motion, config.max_range),
      calibration_(config) {
  config_.validate();
}

double AdaptiveThreshold::sigma() const {
  if (samples_ == 0) return initial_;
  return std::sqrt(sse_ / static_cast<double>(samples_));
}

void AdaptiveThreshold::update(const Mat4& predicted, const Mat4& registered) {
  const double deviation = model_error(se3_inverse(predicted) * registered, max_range_);
  if (deviation > min_motion_) {
    sse_ += deviation * deviation;
    ++samples_;
  }
}

double LidarOdometry::sigma() const { return threshold_.sigma(); }

std::vector<Sample> LidarOdometry::prepare(const cloud::KeypointCloud& keypoints) const {
  std::vector<Sample> out;
  out.reserve(keypoints.points.size());
  const double r2min = config_.min_range * config_.min_range;
  const double r2max = config_.max_range * config_.max_range;
  for (const cloud::Keypoint& k : keypoints.points) {
    const Vec3 p = k.position.cast<double>();
    if (!p.allFinite()) continue;
    const double r2 = p.squaredNorm();
    if (r2 < r2min || r2 > r2max) continue;
    Sample s;
    s.laser = k.laser;
    s.p = calibration_.corrected(p, k.laser);  // unchanged while no estimate exists
    const Vec3 n = k.normal.cast<double>();
    const double nn = n.norm();
    // A keypoint without a usable normal can only be a point-to-point term.
    s.planar = k.planar() && std::isfinite(nn) && nn > 0.5;
    s.n = s.planar ? Vec3(n / nn) : Vec3::UnitZ();
    s.t = keypoints.has_times && std::isfinite(k.time) ? static_cast<double>(k.time) : 0.0;
    out.push_back(s);
  }
  return out;
}

void LidarOdometry::update_map(const std::vector<Sample>& samples, const State& x, bool continuous) {
  std::vector<MapPoint> points;
  points.reserve(samples.size());
  const Mat4 Tinv = se3_inverse(x.T);
  for (const Sample& s : samples) {
    const Mat4 Ti = continuous ? se3_inverse(pose_at(x.T, x.w, s.t)) : Tinv;
    MapPoint mp;
    mp.position = Ti.topLeftCorner<3, 3>() * s.p + Ti.topRightCorner<3, 1>();
    mp.normal = Ti.topLeftCorner<3, 3>() * s.n;
    mp.planar = s.planar;
    points.push_back(mp);
  }
  map_.add(points);
  map_.remove_far(Tinv.topRightCorner<3, 1>(), config_.max_range);
}

void LidarOdometry::observe_at_pose(const cloud::KeypointCloud& keypoints, const Mat4& T_w_s, const AtPose& how) {
  const std::vector<Sample> samples = prepare(keypoints);
  State x;
  x.T = se3_inverse(T_w_s);
  if (!poses_.empty()) {
    // A known pose leaves only the sensor's error in the residuals: a gate and kernel of its size.
    std::vector<Correspondence> matches = match(samples, map_, x, how.gate, false, config_);
    if (how.plane_radius > 0.0) matches = with_map_planes(std::move(matches), map_, how.plane_radius);
    calibration_.add_frame(samples, matches, x.T, Vec6::Zero(), false, how.gate / (3.0 * config_.plane_sigma),
                           how.min_range);
  }
  update_map(samples, x, false);
  poses_.push_back(T_w_s);
}

void LidarOdometry::learn_calibration(const std::vector<Sample>& samples, const RegistrationResult& reg,
                                      const RegistrationOptions& opt, const FrameResult& out) {
  // A frame whose motion is not to be trusted would teach the calibration its own error. A
  // degenerate frame (a straight canyon: motion along it weakly held) still fits its planes.
  if (!reg.ok || out.fallback || out.suspect || reg.solution_matches.empty()) return;
  calibration_.add_frame(samples, reg.solution_matches, reg.measured.T, reg.measured.w, opt.continuous, opt.gm_scale,
                         config_.laser_calibration_min_range);
  if (calibration_.frames() >= config_.laser_calibration_start) calibration_.update();
}

RegistrationResult LidarOdometry::register_from_speeds(const std::vector<Sample>& samples, Window& window,
                                                       const RegistrationOptions& opt, const OdometryConfig& config) {
  struct Candidate {
    RegistrationResult reg;
    Window window;
  };
  std::vector<Candidate> candidates;
  std::size_t most_matches = 0;
  int iterations = 0;
  // Standing still is solved in full; the other guesses get a few iterations each (enough to
  // show whether they lead somewhere better), and a winner among them is then solved in full.
  RegistrationOptions probe = opt;
  probe.max_iterations = std::min(opt.max_iterations, 10);
  for (const double v : config_.initial_speeds) {
    Window w = window;
    w.current.w = Vec6::Zero();
    w.current.w(0) = -v;  // STEAM body velocity: forward motion has nu_x < 0
    w.current.T = se3_exp(window.dt * w.current.w) * window.previous.T;
    RegistrationResult r = register_frame_window(samples, map_, w, v == 0.0 ? opt : probe, config);
    iterations += r.iterations;
    spdlog::debug("odometry: frame 1 from {} m/s: cost {:.6g}, {} matches, {} inliers", v, r.cost, r.matches,
                  r.inliers);
    if (!r.ok || r.matches == 0) continue;
    most_matches = std::max(most_matches, r.matches);
    candidates.push_back({r, w});
  }
  // The cost per match decides: the right guess aligns more tightly, but a scan moved forward
  // also sees more that frame 0 did not, so it has fewer matches and the plain sum (or a penalty
  // per unmatched keypoint) would favour staying put. A guess that slid off the map (under half
  // the matches of the best) is out.
  // A moving guess must beat standing still clearly (by kMargin), so that a near-tie keeps the
  // plain start.
  constexpr double kMargin = 0.8;
  const auto per_match = [](const RegistrationResult& r) { return r.cost / static_cast<double>(r.matches); };
  const Candidate* best = nullptr;
  double best_score = 0.0;
  for (const Candidate& c : candidates) {
    if (2 * c.reg.matches < most_matches) continue;
    const double score = per_match(c.reg) / (c.window.current.w(0) == 0.0 ? kMargin : 1.0);
    if (best == nullptr || score < best_score) {
      best = &c;
      best_score = score;
    }
  }
  if (best == nullptr) return register_frame_window(samples, map_, window, opt, config);
  window = best->window;
  RegistrationResult out = best->reg;
  if (best->window.current.w(0) != 0.0) {
    Window w = best->window;
    w.current = best->reg.current;
    out = register_frame_window(samples, map_, w, opt, config);
    if (!out.ok) out = best->reg;
    iterations += out.iterations;
  }
  out.iterations = iterations;
  return out;
}

namespace {
double median(const std::deque<double>& values) {
  std::vector<double> v(values.begin(), values.end());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

void LidarOdometry::resolve_velocity_step(const std::vector<Sample>& samples, const Window& window,
                                          const RegistrationOptions& opt, const OdometryConfig& config,
                                          RegistrationResult& reg, FrameResult& out) {
  if (!reg.ok || config.velocity_from_scan || config.velocity_step_cost_ratio <= 0.0 ||
      recent_costs_per_match_.size() < 5 || reg.matches == 0)
    return;
  const double typical = median(recent_costs_per_match_);
  const double cost = reg.cost / static_cast<double>(reg.matches);
  if (cost <= config.velocity_step_cost_ratio * typical) return;
  // The scan was deskewed by the predicted velocity and fits far worse than usual: the velocity
  // changed within a frame (a turn on the spot starting or stopping at once). Let this scan
  // inform its own velocity, from the fit it has.
  OdometryConfig joint = config;
  joint.velocity_from_scan = true;
  Window from = window;
  from.current = reg.current;
  RegistrationResult again = register_frame_window(samples, map_, from, opt, joint);
  if (!again.ok || again.cost >= reg.cost) return;
  again.iterations += reg.iterations;
  reg = again;
  out.velocity_resolved = true;
  add_warning(out, fmt::format("frame {}: cost per match {:.3g}, over {} x the recent median {:.3g}: the scan's "
                               "deskew velocity solved with the pose",
                               poses_.size(), cost, config.velocity_step_cost_ratio, typical));
}

void LidarOdometry::retry_from_wide_basin(const std::vector<Sample>& samples, const Window& predicted,
                                          const RegistrationOptions& opt, const OdometryConfig& config, std::size_t k,
                                          RegistrationResult& reg, FrameResult& out) {
  if (!reg.ok || config_.basin_retry_ratio <= 0.0 || recent_inlier_fractions_.size() < 5 || samples.empty()) return;
  const double typical = median(recent_inlier_fractions_);
  const auto fraction = [&](const RegistrationResult& r) {
    return static_cast<double>(r.inliers) / static_cast<double>(samples.size());
  };
  const double before = fraction(reg);
  if (before >= config_.basin_retry_ratio * typical) return;
  RegistrationOptions wide = opt;
  wide.gate = std::max(opt.gate, config_.gate_sigmas * config_.initial_threshold);
  wide.gm_scale = std::max(opt.gm_scale, config_.initial_threshold / (3.0 * config_.plane_sigma));
  const RegistrationResult coarse = register_frame_window(samples, map_, predicted, wide, config);
  if (coarse.ok) {
    Window from = predicted;
    from.current = coarse.current;
    RegistrationResult fine = register_frame_window(samples, map_, from, opt, config);
    fine.iterations += coarse.iterations + reg.iterations;
    if (fine.ok && fine.inliers > reg.inliers) {
      reg = fine;
      out.retried = true;
    }
  }
  const double after = fraction(reg);
  out.suspect = after < config_.basin_retry_ratio * typical;
  add_warning(out, fmt::format("frame {}: inlier fraction {:.3f}, under {} x the recent median {:.3f}; {}", k, before,
                               config_.basin_retry_ratio, typical,
                               out.retried ? fmt::format("solved again from the wide gate: {:.3f}", after)
                                           : std::string("solving again from the wide gate did not fit better")) +
                       (out.suspect ? " (suspect: the motion of this frame is not to be trusted)" : ""));
}

void LidarOdometry::bootstrap_first_frame(const std::vector<Sample>& samples, double timestamp, bool continuous,
                                          FrameResult& out) {
  // The first frame defines the world: T_w_s(0) = I; its velocity is unknown.
  last_ = State{};
  Vec12 sig;
  sig << Vec6::Constant(1e-6), Vec6::Constant(config_.initial_velocity_sigma);
  last_W_ = Mat12(sig.cwiseInverse().asDiagonal());
  last_time_ = timestamp;
  update_map(samples, last_, continuous);
  if (continuous) first_samples_ = samples;
  poses_.push_back(Mat4::Identity());
  if (samples.size() < config_.min_matches) add_warning(out, fmt::format("frame 0: only {} keypoints", samples.size()));
}

double LidarOdometry::frame_interval(double timestamp, std::size_t k, FrameResult& out) const {
  const double dt = timestamp - last_time_;
  if (std::isfinite(dt) && dt > 1e-6) return dt;
  add_warning(out, fmt::format("frame {}: time stamp not increasing (dt = {}), using 0.1 s", k, dt));
  return 0.1;
}

Window LidarOdometry::predict(double dt) const {
  Window window;
  window.previous = last_;
  window.previous_W = last_W_;
  window.dt = dt;
  window.current.T = se3_exp(dt * last_.w) * last_.T;
  window.current.w = last_.w;
  return window;
}

RegistrationOptions LidarOdometry::frame_options(std::size_t k, bool continuous) const {
  const double sig = sigma();
  RegistrationOptions opt;
  opt.gate = config_.fixed_gate > 0.0 ? config_.fixed_gate : config_.gate_sigmas * sig;
  opt.gm_scale = config_.gm_scale > 0.0 ? config_.gm_scale : sig / (3.0 * config_.plane_sigma);
  opt.continuous = continuous;
  opt.max_iterations = k <= 2 ? config_.first_frame_iterations : config_.max_iterations;
  return opt;
}

OdometryConfig LidarOdometry::config_for_frame(const std::vector<Sample>& samples, std::size_t k,
                                               FrameResult& out) const {
  // A scene without planes (vegetation, an open field): the point-to-point terms are all there is.
  OdometryConfig frame_config = config_;
  if (!config_.use_nonplanar) {
    const auto planar = static_cast<std::size_t>(
        std::count_if(samples.begin(), samples.end(), [](const Sample& s) { return s.planar; }));
    if (planar < config_.min_planar_keypoints) {
      frame_config.use_nonplanar = true;
      add_warning(out, fmt::format("frame {}: only {} planar keypoints, point-to-point terms used too", k, planar));
    }
  }
  return frame_config;
}

RegistrationResult LidarOdometry::register_second_frame(const std::vector<Sample>& samples, Window& window,
                                                        const RegistrationOptions& opt, const OdometryConfig& config,
                                                        bool continuous) {
  RegistrationResult reg = config_.initial_speeds.empty() ? register_frame_window(samples, map_, window, opt, config)
                                                          : register_from_speeds(samples, window, opt, config);
  for (int pass = 0; pass < 3 && continuous && reg.ok; ++pass) {
    // Frame 0 entered the map with an unknown (zero) velocity, so its points were not
    // de-skewed. Frame 1's window has now estimated varpi_0: rebuild the map from frame 0 with it
    // and register frame 1 again against the corrected map, until varpi_0 settles.
    map_.clear();
    update_map(first_samples_, reg.previous, continuous);
    window.current = reg.current;
    RegistrationResult again = register_frame_window(samples, map_, window, opt, config);
    if (!again.ok) break;
    const double change = (again.previous.w - reg.previous.w).norm();
    again.iterations += reg.iterations;
    reg = again;
    if (change < 1e-3) break;
  }
  if (reg.ok && config_.first_frame_refine > 0.0) {
    // Frame 1 had to start from standing still with the wide initial gate and Geman-McClure
    // scale, which let far matches bias it; once it is close, tighten both and solve again.
    RegistrationOptions fine = opt;
    fine.gate *= config_.first_frame_refine;
    fine.gm_scale *= config_.first_frame_refine;
    window.current = reg.current;
    RegistrationResult again = register_frame_window(samples, map_, window, fine, config);
    if (again.ok) {
      again.iterations += reg.iterations;
      reg = again;
    }
  }
  return reg;
}

void LidarOdometry::score_fit(const RegistrationResult& reg, std::size_t samples, std::size_t k, FrameResult& out) {
  out.inlier_fraction = samples == 0 ? 0.0 : static_cast<double>(reg.inliers) / static_cast<double>(samples);
  if (samples > 0) {
    recent_inlier_fractions_.push_back(out.inlier_fraction);
    while (recent_inlier_fractions_.size() > config_.basin_retry_window) recent_inlier_fractions_.pop_front();
  }
  if (reg.matches > 0) {
    recent_costs_per_match_.push_back(reg.cost / static_cast<double>(reg.matches));
    while (recent_costs_per_match_.size() > config_.basin_retry_window) recent_costs_per_match_.pop_front();
  }
  out.final_cost = reg.cost;
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(reg.pose_information, Eigen::EigenvaluesOnly);
  out.min_eigenvalue = eig.eigenvalues()(0);
  out.degeneracy = relative_degeneracy(reg.pose_information);
  out.degenerate = out.min_eigenvalue < config_.degeneracy_eigenvalue || out.degeneracy < config_.degeneracy_ratio;
  if (out.degenerate) {
    add_warning(out, fmt::format("frame {}: degenerate geometry (smallest information eigenvalue {:.3g}, "
                                 "relative {:.3g})",
                                 k, out.min_eigenvalue, out.degeneracy));
  }
  spdlog::debug("odometry: frame {} degeneracy {:.4g}", k, out.degeneracy);
}

State LidarOdometry::accept(const RegistrationResult& reg, const Window& window, const Mat4& predicted,
                            std::size_t samples, std::size_t k, FrameResult& out) {
  State cur;
  if (reg.ok) {
    cur = reg.current;
    if (!config_.use_motion_prior) cur.w = se3_log(cur.T * se3_inverse(reg.previous.T)) / window.dt;
    last_W_ = whitening(marginal_of_current(reg.information));
    if (!last_W_.allFinite()) last_W_ = window.previous_W;
    score_fit(reg, samples, k, out);
    threshold_.update(predicted, cur.T);
  } else {
    // Matching failed: trust the motion prior alone; keep the previous marginal's confidence.
    cur = window.current;
    out.fallback = true;
    ++fallbacks_;
    add_warning(out, fmt::format("frame {}: registration failed ({} matches of {} keypoints), using the motion "
                                 "prior ({} fallbacks so far)",
                                 k, reg.matches, samples, fallbacks_));
  }
  if (!cur.T.allFinite() || !cur.w.allFinite()) {  // cannot happen by construction; never emit NaN
    cur = State{last_.T, Vec6::Zero()};
    if (!out.fallback) ++fallbacks_;
    out.fallback = true;
    add_warning(
        out, fmt::format("frame {}: non-finite state, holding the previous pose ({} fallbacks so far)", k, fallbacks_));
  }
  cur.T = orthonormalize(cur.T);
  return cur;
}

FrameResult LidarOdometry::register_frame(const cloud::KeypointCloud& keypoints, double timestamp) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t k = poses_.size();
  FrameResult out;
  const std::vector<Sample> samples = prepare(keypoints);
  out.keypoints = samples.size();
  const bool continuous = config_.continuous_time && keypoints.has_times;
  if (k == 0) {
    bootstrap_first_frame(samples, timestamp, continuous, out);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  Window window = predict(frame_interval(timestamp, k, out));
  const RegistrationOptions opt = frame_options(k, continuous);
  out.gate = opt.gate;
  const OdometryConfig frame_config = config_for_frame(samples, k, out);
  const Window predicted = window;
  RegistrationResult reg = k == 1 ? register_second_frame(samples, window, opt, frame_config, continuous)
                                  : register_frame_window(samples, map_, window, opt, frame_config);
  if (k > 2) retry_from_wide_basin(samples, predicted, opt, frame_config, k, reg, out);
  if (k > 2 && continuous) resolve_velocity_step(samples, window, opt, frame_config, reg, out);
  out.iterations = reg.iterations;
  out.matches = reg.matches;
  const State cur = accept(reg, window, predicted.current.T, samples.size(), k, out);
  last_ = cur;
  last_time_ = timestamp;
  if (config_.laser_calibration) learn_calibration(samples, reg, opt, out);
  update_map(samples, cur, continuous);
  out.T_w_s = se3_inverse(cur.T);
  out.velocity = cur.w;
  poses_.push_back(out.T_w_s);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace debias::odometry
