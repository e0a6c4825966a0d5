#include "debias/odometry/registration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ceres_terms.hpp"
#include "debias/base/for_blocks.hpp"

namespace debias::odometry {

using namespace geometry;
namespace {

// Adds the motion prior and the marginal prior of x_{k-1} to the 24-dim system over
// [eps_{k-1}, delta_{k-1}, eps_k, delta_k].
double add_priors(const Window& window, const State& prev, const State& cur, const Mat12& W_motion,
                  bool use_motion_prior, Mat24& H, Vec24& g) {
  double cost = 0.0;
  {
    Mat12x6 Je, Jw;
    const Vec12 r =
        state_prior_residual(prev.T, prev.w, window.previous.T, window.previous.w, window.previous_W, &Je, &Jw);
    Eigen::Matrix<double, 12, 12> J;
    J << Je, Jw;
    H.topLeftCorner<12, 12>() += J.transpose() * J;
    g.head<12>() += J.transpose() * r;
    cost += 0.5 * r.squaredNorm();
  }
  if (use_motion_prior) {
    Mat12x6 J1, J2, J3, J4;
    const Vec12 r = motion_prior_residual(prev.T, prev.w, cur.T, cur.w, window.dt, W_motion, &J1, &J2, &J3, &J4);
    Eigen::Matrix<double, 12, 24> J;
    J << J1, J2, J3, J4;
    H += J.transpose() * J;
    g += J.transpose() * r;
    cost += 0.5 * r.squaredNorm();
  }
  return cost;
}

void apply_step(const Vec24& dx, State& prev, State& cur) {
  prev.T = se3_exp(dx.segment<6>(0)) * prev.T;
  prev.w += dx.segment<6>(6);
  cur.T = se3_exp(dx.segment<6>(12)) * cur.T;
  cur.w += dx.segment<6>(18);
}

bool finite_state(const State& x) { return x.T.allFinite() && x.w.allFinite(); }

/// sqrt(1 + (r n.e / elevation_weight_range)^2) for a point p (sensor frame) on a plane of world
/// normal n, with e the unit direction in which p moves when its laser's elevation angle grows.
double elevation_sigma_scale(const Vec3& p, const Mat4& T_w_s, const Vec3& n_world, const OdometryConfig& config) {
  const double horizontal = p.head<2>().norm();
  const double r = p.norm();
  if (r <= 0.0 || horizontal <= 0.0) return 1.0;
  const double sin_el = p.z() / r, cos_el = horizontal / r;
  const Vec3 e(-sin_el * p.x() / horizontal, -sin_el * p.y() / horizontal, cos_el);
  const Vec3 n = T_w_s.topLeftCorner<3, 3>().transpose() * n_world;
  const double lever = r * n.dot(e) / config.elevation_weight_range;
  return std::sqrt(1.0 + lever * lever);
}

}  // namespace

std::vector<Correspondence> match(const std::vector<Sample>& samples, const VoxelMap& map, const State& x, double gate,
                                  bool continuous, const OdometryConfig& config) {
  const std::size_t n = samples.size();
  const std::size_t block = std::max<std::size_t>(1, config.block_size);
  std::vector<std::vector<Correspondence>> parts(base::block_count(n, block));
  const Mat4 Tinv = se3_inverse(x.T);
  base::for_blocks(n, block, [&](std::size_t begin, std::size_t end, std::size_t b) {
    auto& out = parts[b];
    out.reserve(end - begin);
    for (std::size_t i = begin; i < end; ++i) {
      const Sample& s = samples[i];
      if (!s.planar && !config.use_nonplanar) continue;
      const Mat4 Ti = continuous ? se3_inverse(pose_at(x.T, x.w, s.t)) : Tinv;
      const Vec3 xw = Ti.topLeftCorner<3, 3>() * s.p + Ti.topRightCorner<3, 1>();
      const auto nb = map.nearest(xw, gate);
      if (nb.point == nullptr) continue;
      Correspondence c;
      c.p = s.p;
      c.q = nb.point->position;
      c.t = s.t;
      c.sample = i;
      if (config.normal_source == NormalSource::kKeypoint) {
        // The keypoint's plane, rotated into the world by the current estimate and then held
        // fixed until the next re-match (like q itself).
        c.planar = s.planar;
        c.n = Ti.topLeftCorner<3, 3>() * s.n;
      } else {
        // The plane an earlier scan saw there (the map point's stored keypoint normal), where it
        // has one; a planar keypoint matched to a non-planar map point keeps its own plane
        // rather than losing the term (results/odometry/map-normals.md).
        c.planar = s.planar;
        c.n = Ti.topLeftCorner<3, 3>() * s.n;
        if (c.planar && nb.point->planar) c.n = nb.point->normal;
      }
      if (c.planar && config.elevation_weight_range > 0.0) c.sigma_scale = elevation_sigma_scale(s.p, Ti, c.n, config);
      out.push_back(c);
    }
  });
  std::vector<Correspondence> all;
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  all.reserve(total);
  for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

namespace {

// Replaces c's map point and normal by the centroid and least-variance axis of the map's points
// within `radius` of that point (the axis oriented like c's normal); false when they are too few
// or not flat. `scratch` is reused across matches.
bool refit_plane(Correspondence& c, const VoxelMap& map, double radius, std::vector<const MapPoint*>& scratch) {
  // Flat enough: the thickness across the plane at most a fifth of the narrower extent within it
  // (variances 1/25), and that extent at least a tenth of the wider one (not a line: one scan
  // ring, a pole); enough points for a fit.
  constexpr std::size_t kMinPoints = 6;
  constexpr double kMaxVarianceRatio = 0.04;
  constexpr double kMinSpreadRatio = 0.01;
  scratch.clear();
  map.within(c.q, radius, scratch);
  if (scratch.size() < kMinPoints) return false;
  Vec3 mean = Vec3::Zero();
  for (const MapPoint* mp : scratch) mean += mp->position;
  mean /= static_cast<double>(scratch.size());
  Mat3 cov = Mat3::Zero();
  for (const MapPoint* mp : scratch) cov += (mp->position - mean) * (mp->position - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);  // eigenvalues ascending
  const Vec3 lambda = eig.eigenvalues();
  if (eig.info() != Eigen::Success || lambda(0) > kMaxVarianceRatio * lambda(1) ||
      lambda(1) < kMinSpreadRatio * lambda(2))
    return false;
  const Vec3 normal = eig.eigenvectors().col(0);
  c.n = normal.dot(c.n) < 0.0 ? Vec3(-normal) : normal;
  c.q = mean;
  return true;
}

}  // namespace

std::vector<Correspondence> with_map_planes(std::vector<Correspondence> matches, const VoxelMap& map, double radius) {
  std::vector<const MapPoint*> scratch;
  std::size_t kept = 0;
  for (Correspondence& c : matches)
    if (c.planar && refit_plane(c, map, radius, scratch)) matches[kept++] = c;
  matches.resize(kept);
  return matches;
}

NormalEquations accumulate(const std::vector<Correspondence>& matches, const State& x, const GemanMcClure& loss,
                           bool continuous, const OdometryConfig& config) {
  const std::size_t n = matches.size();
  const std::size_t block = std::max<std::size_t>(1, config.block_size);
  std::vector<NormalEquations> parts(base::block_count(n, block));
  const double inv_plane = 1.0 / config.plane_sigma;
  const double inv_point = 1.0 / config.point_sigma;
  const bool scan_informs_velocity = continuous && config.velocity_from_scan;
  base::for_blocks(n, block, [&](std::size_t begin, std::size_t end, std::size_t b) {
    NormalEquations& ne = parts[b];
    Mat3x6 Je, Jw;
    for (std::size_t i = begin; i < end; ++i) {
      const Correspondence& c = matches[i];
      const Vec3 e = measurement_error(x.T, x.w, c.p, c.q, c.t, continuous, &Je, &Jw);
      if (!scan_informs_velocity) Jw.setZero();
      if (c.planar) {
        const Vec3 nw = c.n * (inv_plane / c.sigma_scale);
        const double r = nw.dot(e);
        Eigen::Matrix<double, 1, 12> J;
        J << nw.transpose() * Je, nw.transpose() * Jw;
        const double s = r * r;
        const double w = loss.weight(s);
        ne.H.noalias() += w * J.transpose() * J;
        ne.g.noalias() += (w * r) * J.transpose();
        ne.cost += loss.rho(s);
        if (s < loss.c2) ++ne.inliers;
      } else {
        const Vec3 r = e * inv_point;
        Eigen::Matrix<double, 3, 12> J;
        J << Je * inv_point, Jw * inv_point;
        const double s = r.squaredNorm();
        const double w = loss.weight(s);
        ne.H.noalias() += w * J.transpose() * J;
        ne.g.noalias() += w * J.transpose() * r;
        ne.cost += loss.rho(s);
        if (s < loss.c2) ++ne.inliers;
      }
    }
  });
  NormalEquations total;
  for (const auto& p : parts) {  // fixed order: thread-count independent
    total.H += p.H;
    total.g += p.g;
    total.cost += p.cost;
    total.inliers += p.inliers;
  }
  return total;
}

namespace {

// Full window information and cost at (prev, cur) for the given matches.
// `deskewed_by` is the state the scan's points are deskewed with: cur, or cur with the fixed
// deskew velocity.
void evaluate_window(const std::vector<Correspondence>& matches, const Window& window, const State& prev,
                     const State& cur, const State& deskewed_by, const GemanMcClure& loss, const Mat12& W_motion,
                     bool continuous, const OdometryConfig& config, RegistrationResult& res) {
  const NormalEquations ne = accumulate(matches, deskewed_by, loss, continuous, config);
  Mat24 H = Mat24::Zero();
  Vec24 g = Vec24::Zero();
  H.bottomRightCorner<12, 12>() = ne.H;
  g.tail<12>() = ne.g;
  res.cost = ne.cost + add_priors(window, prev, cur, W_motion, config.use_motion_prior, H, g);
  res.information = H;
  res.pose_information = ne.H.topLeftCorner<6, 6>();
  res.inliers = ne.inliers;
  res.matches = matches.size();
}

bool small_step(const Mat4& before, const Mat4& after, double translation, double rotation) {
  const Vec6 d = se3_log(after * se3_inverse(before));
  return d.head<3>().norm() < translation && d.tail<3>().norm() < rotation;
}

bool converged_step(const Mat4& before, const Mat4& after, const OdometryConfig& config) {
  return small_step(before, after, config.convergence_translation, config.convergence_rotation);
}

void solve_ceres(const std::vector<Correspondence>& matches, const Window& window, State& prev, State& cur,
                 const RegistrationOptions& options, const Mat12& W_motion, const OdometryConfig& config) {
  double p1[12], p2[12];
  pose_to_params(prev.T, p1);
  pose_to_params(cur.T, p2);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  PoseManifold manifold;
  GemanMcClureLoss loss(options.gm_scale);
  problem.AddParameterBlock(p1, 12, &manifold);
  problem.AddParameterBlock(p2, 12, &manifold);
  problem.AddParameterBlock(prev.w.data(), 6);
  problem.AddParameterBlock(cur.w.data(), 6);
  // Without velocity_from_scan the points are deskewed by the predicted velocity, held fixed
  // (see register_frame_window), so only the motion prior (the poses) moves the velocity.
  Vec6 scan_w = window.current.w;
  double* measured_w = config.velocity_from_scan ? cur.w.data() : scan_w.data();
  if (!config.velocity_from_scan) {
    problem.AddParameterBlock(scan_w.data(), 6);
    problem.SetParameterBlockConstant(scan_w.data());
  }
  for (const Correspondence& c : matches) {
    if (c.planar) {
      problem.AddResidualBlock(
          new PointToPlaneCost(c.p, c.q, c.n, c.t, options.continuous, config.plane_sigma * c.sigma_scale), &loss, p2,
          measured_w);
    } else {
      problem.AddResidualBlock(new PointToPointCost(c.p, c.q, c.t, options.continuous, config.point_sigma), &loss, p2,
                               measured_w);
    }
  }
  problem.AddResidualBlock(new StatePriorCost(window.previous.T, window.previous.w, window.previous_W), nullptr, p1,
                           prev.w.data());
  if (config.use_motion_prior) {
    problem.AddResidualBlock(new MotionPriorCost(window.dt, W_motion), nullptr, p1, prev.w.data(), p2, cur.w.data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = config.ceres_inner_iterations;
  so.num_threads = 1;  // Ceres' own reductions are not thread-count independent
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  prev.T = pose_from_params(p1);
  cur.T = pose_from_params(p2);
}

}  // namespace

RegistrationResult register_frame_window(const std::vector<Sample>& samples, const VoxelMap& map, const Window& window,
                                         const RegistrationOptions& options, const OdometryConfig& config) {
  RegistrationResult res;
  State prev = window.previous;
  State cur = window.current;
  const GemanMcClure loss(options.gm_scale);
  const Vec6 qc = (Vec6() << Vec3::Constant(config.qc_translation), Vec3::Constant(config.qc_rotation)).finished();
  const Mat12 W_motion = whitening(motion_prior_information(window.dt, qc));
  std::vector<Correspondence> matches;
  // Without velocity_from_scan the scan is deskewed by the velocity predicted before the solve
  // (the previous frame's), held fixed while the pose is solved: fed back within the solve, the
  // pose-implied velocity shears the scan, which moves the pose (a z velocity shear reads as a
  // roll), an unstable loop in the box-world test.
  const auto measured = [&](const State& x) {
    if (!options.continuous || config.velocity_from_scan) return x;
    State m = x;
    m.w = window.current.w;
    return m;
  };
  const bool may_skip =
      config.solver == SolverKind::kGaussNewton && config.rematch_translation > 0.0 && config.rematch_rotation > 0.0;
  bool rematch = true;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (rematch) matches = match(samples, map, measured(cur), options.gate, options.continuous, config);
    res.iterations = it + 1;
    if (matches.size() < config.min_matches) {
      res.matches = matches.size();
      return res;  // ok = false: the caller falls back to the motion prior
    }
    const Mat4 before = cur.T;
    if (config.solver == SolverKind::kCeres) {
      solve_ceres(matches, window, prev, cur, options, W_motion, config);
    } else {
      const NormalEquations ne = accumulate(matches, measured(cur), loss, options.continuous, config);
      Mat24 H = Mat24::Zero();
      Vec24 g = Vec24::Zero();
      H.bottomRightCorner<12, 12>() = ne.H;
      g.tail<12>() = ne.g;
      add_priors(window, prev, cur, W_motion, config.use_motion_prior, H, g);
      // A tiny ridge keeps the step finite when a direction is unobservable (the velocity in
      // discrete time without a motion prior, a degenerate scene); it changes nothing otherwise.
      H.diagonal().array() += 1e-9 * (1.0 + H.diagonal().array());
      const Vec24 dx = -H.ldlt().solve(g);
      if (!dx.allFinite()) return res;
      apply_step(dx, prev, cur);
    }
    if (!finite_state(prev) || !finite_state(cur)) return res;
    if (converged_step(before, cur.T, config)) {
      res.converged = true;
      break;
    }
    rematch = !may_skip || !small_step(before, cur.T, config.rematch_translation, config.rematch_rotation);
  }
  // Report cost and information at the solution with matches of the final estimate (those of
  // the last iteration when it moved the pose by less than the re-match threshold).
  if (!(may_skip && res.converged))
    matches = match(samples, map, measured(cur), options.gate, options.continuous, config);
  if (matches.size() < config.min_matches) {
    res.matches = matches.size();
    return res;
  }
  evaluate_window(matches, window, prev, cur, measured(cur), loss, W_motion, options.continuous, config, res);
  res.previous = prev;
  res.current = cur;
  res.ok = std::isfinite(res.cost);
  if (config.laser_calibration) {
    res.measured = measured(cur);
    res.solution_matches = std::move(matches);
  }
  return res;
}

}  // namespace debias::odometry
