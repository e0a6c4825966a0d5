// Odometry on the real KITTI snippets 00..05 (10 frames each, ~123k points a scan; run by
// scripts/bench_odometry.sh, results in results/odometry/).
//
// Keypoints come from the extract stage (cloud::extract_keypoints, thresholds chosen per
// sequence for 5 % of the points, as the paper, plus up to 1000 ground samples as the pipeline
// default stages.extract.ground_keypoints) and are computed once, outside the timing.
// Timed: LidarOdometry::register_frame alone, on one thread (tbb::task_arena(1)).
// Accuracy: per-frame relative pose error against the ground truth (the window error of docs/architecture.md with
// kappa = 1): T_err = T_gt(k,k-1) T_odom(k,k-1)^-1, mean translation (cm) and rotation (deg)
// over frames 1..9. Targets: <= 3 cm, <= 0.1 deg, >= 40 frames/s.
//
// A peer on the same scans and the same metric: PCL's Generalized-ICP frame to frame
// (BM_PclGicpKitti), an implementation independent of ours. On snippet 00 both find the same
// accelerating motion (0.68 -> 0.82 m a frame) where the ground truth steps a constant 0.86 m:
// KITTI's ground truth for frames 0..13 of sequence 00 repeats one relative motion to 1e-4 deg
// (scripts/check_ground_truth.py), a constant-velocity fill, not a measurement.
#include <benchmark/benchmark.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "debias/cloud/extract.hpp"
#include "debias/io/kitti.hpp"
#include "debias/odometry/lidar_odometry.hpp"

namespace {

using namespace debias;
using geometry::Mat4;

const char* const kRoot = DEBIAS_DATA_DIR "/kitti-snippets";

struct Sequence {
  std::vector<cloud::KeypointCloud> keypoints;
  std::vector<double> times;
  geometry::Trajectory gt;  // velodyne frame
};

const Sequence& sequence(int id) {
  static std::map<int, Sequence> cache;
  auto it = cache.find(id);
  if (it != cache.end()) return it->second;
  const std::string name = fmt::format("{:02d}", id);
  // DEBIAS_BENCH_ROOT: another KITTI-layout root (e.g. written by `debias simulate`), diagnostics only.
  const char* root = std::getenv("DEBIAS_BENCH_ROOT");
  const io::KittiSequence seq(root != nullptr ? root : kRoot, name);
  std::vector<io::Scan> scans;
  for (std::size_t k = 0; k < seq.size(); ++k) scans.push_back(seq.read_scan(k));
  cloud::ExtractionConfig ec;
  // The pipeline's default ground samples (stages.extract.ground_keypoints);
  // DEBIAS_BENCH_GROUND_KEYPOINTS overrides (0 = the paper's keypoints only).
  ec.ground_samples.count = 1000;
  if (const char* g = std::getenv("DEBIAS_BENCH_GROUND_KEYPOINTS")) ec.ground_samples.count = std::atoi(g);
  ec.set_thresholds(cloud::choose_thresholds(scans, 0.05, ec));
  Sequence s;
  const char* voxel_mode = std::getenv("DEBIAS_BENCH_VOXEL_KEYPOINTS");
  for (const auto& scan : scans) {
    if (voxel_mode == nullptr) {
      s.keypoints.push_back(cloud::extract_keypoints(scan, ec));
      continue;
    }
    // Diagnostic: KISS-ICP-like first point per voxel, point-to-point only.
    const double v = std::atof(voxel_mode);
    std::set<std::tuple<int, int, int>> seen;
    cloud::KeypointCloud kc;
    for (const auto& p : scan.points) {
      const auto key = std::make_tuple(static_cast<int>(std::floor(p.x / v)), static_cast<int>(std::floor(p.y / v)),
                                       static_cast<int>(std::floor(p.z / v)));
      if (!seen.insert(key).second) continue;
      cloud::Keypoint kp;
      kp.position = Eigen::Vector3f(p.x, p.y, p.z);
      kc.points.push_back(kp);
    }
    s.keypoints.push_back(kc);
  }
  s.times = seq.times();
  s.gt = seq.ground_truth_velodyne();
  return cache.emplace(id, std::move(s)).first->second;
}

struct Score {
  double trans_cm = 0.0, rot_deg = 0.0, seconds = 0.0, cpu_seconds = 0.0;
  int frames = 0, fallbacks = 0;
  double keypoints = 0.0, iterations = 0.0;
};

// The per-frame relative error of poses (velodyne frame, T_w_s) against the ground truth. The
// rotation error is geometry::accurate_rotation_angle: the devkit's acos of the trace loses a few
// 0.01 degree to the 7-digit ground truth and PCL's float transform.
void score_against_ground_truth(const std::vector<Mat4>& poses, const geometry::Trajectory& gt, int id, Score& sc) {
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const Mat4 rel_gt = geometry::se3_inverse(gt[k]) * gt[k - 1];
    const Mat4 rel_odo = geometry::se3_inverse(poses[k]) * poses[k - 1];
    const Mat4 err = rel_gt * geometry::se3_inverse(rel_odo);
    sc.trans_cm += 100.0 * err.topRightCorner<3, 1>().norm();
    sc.rot_deg += geometry::accurate_rotation_angle(err.topLeftCorner<3, 3>()) * 180.0 / M_PI;
    if (std::getenv("DEBIAS_BENCH_VERBOSE") != nullptr) {
      const Eigen::Vector3d e = err.topRightCorner<3, 1>();
      const Eigen::Vector3d phi = geometry::se3_log(err).tail<3>() * 180.0 / M_PI;
      std::fprintf(
          stderr,
          "seq %02d frame %zu: err %.2f cm (%.1f %.1f %.1f) %.3f deg (%.3f %.3f %.3f), gt step %.3f m, odo %.3f m\n",
          id, k, 100.0 * e.norm(), 100 * e.x(), 100 * e.y(), 100 * e.z(),
          geometry::accurate_rotation_angle(err.topLeftCorner<3, 3>()) * 180.0 / M_PI, phi.x(), phi.y(), phi.z(),
          rel_gt.topRightCorner<3, 1>().norm(), rel_odo.topRightCorner<3, 1>().norm());
    }
  }
  const double n = static_cast<double>(poses.size() - 1);
  sc.trans_cm /= n;
  sc.rot_deg /= n;
}

Score run(const odometry::OdometryConfig& config, int id) {
  const Sequence& s = sequence(id);
  odometry::LidarOdometry odo(config);
  Score sc;
  std::vector<Mat4> poses;
  for (std::size_t k = 0; k < s.keypoints.size(); ++k) {
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    const auto r = odo.register_frame(s.keypoints[k], s.times[k]);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    poses.push_back(r.T_w_s);
    if (k > 0) {
      sc.seconds += r.seconds;
      sc.cpu_seconds +=
          static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
      sc.fallbacks += r.fallback ? 1 : 0;
      sc.keypoints += static_cast<double>(r.keypoints);
      sc.iterations += r.iterations;
      ++sc.frames;
    }
  }
  score_against_ground_truth(poses, s.gt, id, sc);
  sc.keypoints /= sc.frames;
  sc.iterations /= sc.frames;
  return sc;
}

void report(benchmark::State& state, const std::vector<Score>& scores) {
  Score m;
  for (const auto& s : scores) {
    m.trans_cm += s.trans_cm / static_cast<double>(scores.size());
    m.rot_deg += s.rot_deg / static_cast<double>(scores.size());
    m.seconds += s.seconds;
    m.cpu_seconds += s.cpu_seconds;
    m.frames += s.frames;
    m.fallbacks += s.fallbacks;
    m.keypoints += s.keypoints / static_cast<double>(scores.size());
    m.iterations += s.iterations / static_cast<double>(scores.size());
  }
  state.counters["trans_err_cm"] = m.trans_cm;
  state.counters["rot_err_deg"] = m.rot_deg;
  // Wall-clock rate of register_frame, and the rate on CPU time of the registering thread (the
  // fair figure on a shared, oversubscribed machine).
  state.counters["frames_per_s"] = m.frames / m.seconds;
  state.counters["frames_per_cpu_s"] = m.frames / m.cpu_seconds;
  state.counters["fallbacks"] = m.fallbacks;
  state.counters["keypoints"] = m.keypoints;
  state.counters["iterations"] = m.iterations;
}

odometry::OdometryConfig config_for(int solver) {
  odometry::OdometryConfig c;
  c.solver = solver == 0 ? odometry::SolverKind::kGaussNewton : odometry::SolverKind::kCeres;
  // Tuning hooks (not used by scripts/bench_odometry.sh): DEBIAS_ODOM_<FIELD>=value.
  const auto env = [](const char* n, double& v) {
    if (const char* e = std::getenv(n)) v = std::atof(e);
  };
  env("DEBIAS_ODOM_PLANE_SIGMA", c.plane_sigma);
  env("DEBIAS_ODOM_POINT_SIGMA", c.point_sigma);
  env("DEBIAS_ODOM_QC_T", c.qc_translation);
  env("DEBIAS_ODOM_QC_R", c.qc_rotation);
  env("DEBIAS_ODOM_VOXEL", c.voxel_size);
  env("DEBIAS_ODOM_GM", c.gm_scale);
  env("DEBIAS_ODOM_MIN_RANGE", c.min_range);
  env("DEBIAS_ODOM_CONV_T", c.convergence_translation);
  env("DEBIAS_ODOM_CONV_R", c.convergence_rotation);
  env("DEBIAS_ODOM_REMATCH_T", c.rematch_translation);
  env("DEBIAS_ODOM_REMATCH_R", c.rematch_rotation);
  double mpv = c.max_points_per_voxel;
  env("DEBIAS_ODOM_MAX_PTS", mpv);
  c.max_points_per_voxel = static_cast<int>(mpv);
  double iters = c.max_iterations;
  env("DEBIAS_ODOM_ITERS", iters);
  c.max_iterations = static_cast<int>(iters);
  c.first_frame_iterations = std::max(c.first_frame_iterations, c.max_iterations);
  env("DEBIAS_ODOM_MAX_RANGE", c.max_range);
  env("DEBIAS_ODOM_REFINE", c.first_frame_refine);
  double prior = c.use_motion_prior ? 1.0 : 0.0, nonplanar = c.use_nonplanar ? 1.0 : 0.0;
  double normal_map = 0.0;
  env("DEBIAS_ODOM_PRIOR", prior);
  env("DEBIAS_ODOM_NONPLANAR", nonplanar);
  env("DEBIAS_ODOM_NORMAL_MAP", normal_map);
  c.use_motion_prior = prior != 0.0;
  c.use_nonplanar = nonplanar != 0.0;
  if (normal_map != 0.0) c.normal_source = odometry::NormalSource::kMap;
  return c;
}

// One sequence, one thread.
void BM_OdometryKitti(benchmark::State& state) {
  const int id = static_cast<int>(state.range(0));
  const auto config = config_for(static_cast<int>(state.range(1)));
  sequence(id);
  Score sc;
  tbb::task_arena arena(1);
  for (auto _ : state) arena.execute([&] { sc = run(config, id); });
  report(state, {sc});
}
BENCHMARK(BM_OdometryKitti)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0}})
    ->ArgNames({"seq", "ceres"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// All six sequences, one thread: the headline numbers (mean over sequences of the per-frame
// means; every sequence has 9 registered frames, so it equals the mean over all frames).
void BM_OdometryKittiAll(benchmark::State& state) {
  const auto config = config_for(static_cast<int>(state.range(0)));
  for (int id = 0; id < 6; ++id) sequence(id);
  std::vector<Score> scores(6);
  tbb::task_arena arena(1);
  for (auto _ : state) {
    arena.execute([&] {
      for (int id = 0; id < 6; ++id) scores[static_cast<std::size_t>(id)] = run(config, id);
    });
  }
  report(state, scores);
}
BENCHMARK(BM_OdometryKittiAll)->Arg(0)->Arg(1)->ArgName("ceres")->Unit(benchmark::kMillisecond)->Iterations(3);

// The peer: PCL Generalized-ICP, each scan against the one before, from the last step (constant
// velocity; identity for frame 1), on 0.3 m voxel-grid centroids of the points within 2..80 m.
// One thread (PCL's GICP is single-threaded; the k-d trees are built inside the timing).
void BM_PclGicpKitti(benchmark::State& state) {
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  const int id = static_cast<int>(state.range(0));
  const std::string name = fmt::format("{:02d}", id);
  const char* root = std::getenv("DEBIAS_BENCH_ROOT");
  const io::KittiSequence seq(root != nullptr ? root : kRoot, name);
  std::vector<Cloud::Ptr> clouds;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    Cloud::Ptr raw(new Cloud);
    for (const auto& p : seq.read_scan(k).points) {
      const float r2 = p.x * p.x + p.y * p.y + p.z * p.z;
      if (r2 > 4.0F && r2 < 6400.0F) raw->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    }
    Cloud::Ptr down(new Cloud);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(raw);
    grid.setLeafSize(0.3F, 0.3F, 0.3F);
    grid.filter(*down);
    clouds.push_back(down);
  }
  const geometry::Trajectory gt = seq.ground_truth_velodyne();
  Score sc;
  for (auto _ : state) {
    sc = Score{};
    std::vector<Mat4> poses{Mat4::Identity()};
    Eigen::Matrix4f step = Eigen::Matrix4f::Identity();  // T_{k-1,k}
    for (std::size_t k = 1; k < clouds.size(); ++k) {
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
      gicp.setInputSource(clouds[k]);
      gicp.setInputTarget(clouds[k - 1]);
      gicp.setMaxCorrespondenceDistance(2.0);
      gicp.setMaximumIterations(100);
      gicp.setTransformationEpsilon(1e-8);
      Cloud aligned;
      gicp.align(aligned, step);
      step = gicp.getFinalTransformation();
      // PCL's float transform is orthonormal to ~1e-7 only; re-orthonormalise before chaining.
      step.topLeftCorner<3, 3>() = Eigen::Quaternionf(step.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      sc.cpu_seconds +=
          static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
      poses.push_back(poses.back() * step.cast<double>());
      ++sc.frames;
    }
    sc.seconds = sc.cpu_seconds;
    score_against_ground_truth(poses, gt, id, sc);
  }
  report(state, {sc});
}
BENCHMARK(BM_PclGicpKitti)->DenseRange(0, 5)->ArgName("seq")->Unit(benchmark::kMillisecond)->Iterations(1);

// Diagnostic (DEBIAS_BENCH_PAIRS=1): each pair (k-1, k) registered scan to scan, no motion prior,
// from the identity and from the ground-truth step, to tell a local minimum of the odometry from a
// ground truth the scans do not support.
void BM_OdometryPairs(benchmark::State& state) {
  const int id = static_cast<int>(state.range(0));
  if (std::getenv("DEBIAS_BENCH_PAIRS") == nullptr) {
    state.SkipWithError("set DEBIAS_BENCH_PAIRS=1");
    return;
  }
  const Sequence& s = sequence(id);
  auto config = config_for(0);
  config.use_motion_prior = false;
  const auto samples_of = [](const cloud::KeypointCloud& kc) {
    std::vector<odometry::Sample> out;
    for (const auto& k : kc.points) {
      odometry::Sample smp;
      smp.p = k.position.cast<double>();
      if (smp.p.norm() < 1.0 || smp.p.norm() > 100.0) continue;
      const Eigen::Vector3d n = k.normal.cast<double>();
      smp.planar = k.planar() && n.norm() > 0.5;
      smp.n = smp.planar ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
      out.push_back(smp);
    }
    return out;
  };
  for (auto _ : state) {
    for (std::size_t k = 1; k < s.keypoints.size() + 1; ++k) {
      // k == size: the last frame against frame 0 directly (no chain of small steps).
      const std::size_t a = k == s.keypoints.size() ? 0 : k - 1, b = k == s.keypoints.size() ? k - 1 : k;
      odometry::VoxelMap map(config.voxel_size, config.max_points_per_voxel, config.min_point_distance);
      std::vector<odometry::MapPoint> mp;
      for (const auto& smp : samples_of(s.keypoints[a])) mp.push_back({smp.p, smp.n, smp.planar});
      map.add(mp);
      const Mat4 rel_gt = geometry::se3_inverse(s.gt[b]) * s.gt[a];  // T_{b,a}
      for (int init = 0; init < 2; ++init) {
        odometry::Window w;
        w.previous_W = 1e6 * odometry::Mat12::Identity();
        w.current.T = init == 0 ? Mat4::Identity() : rel_gt;
        odometry::RegistrationOptions opt;
        opt.gate = 1.0;
        opt.gm_scale = 0.3;
        opt.max_iterations = 100;
        const auto r = odometry::register_frame_window(samples_of(s.keypoints[b]), map, w, opt, config);
        const Mat4 err = rel_gt * geometry::se3_inverse(r.current.T);
        std::fprintf(stderr,
                     "seq %02d pair %zu-%zu init %s: step %.3f m (gt %.3f), err %.1f cm, rot err (%.3f %.3f %.3f) deg, "
                     "cost %.2f, matches %zu\n",
                     id, a, b, init == 0 ? "I " : "gt", r.current.T.topRightCorner<3, 1>().norm(),
                     rel_gt.topRightCorner<3, 1>().norm(), 100.0 * err.topRightCorner<3, 1>().norm(),
                     180.0 / M_PI * geometry::se3_log(err)(3), 180.0 / M_PI * geometry::se3_log(err)(4),
                     180.0 / M_PI * geometry::se3_log(err)(5), r.cost, r.matches);
      }
    }
  }
}
BENCHMARK(BM_OdometryPairs)->DenseRange(0, 5)->ArgName("seq")->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
