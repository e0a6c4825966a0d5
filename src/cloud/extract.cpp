#include "debias/cloud/extract.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "debias/base/error.hpp"
#include "ground_samples.hpp"
#include "neighbours.hpp"

namespace debias::cloud {
namespace {

// computed[i]: 0 = no geometry, 1 = geometry (normal only where needed), 2 = ground sample
// (geometry and normal).
constexpr std::uint8_t kComputed = 1;
constexpr std::uint8_t kComputedSample = 2;

thread_local std::vector<std::uint8_t> t_sample_candidates;

// At most a few of the top rings missing from a standard ring count.
bool plausible_laser_count(int rings) {
  for (const int lasers : {16, 32, 64, 128}) {
    if (rings <= lasers && rings >= lasers - lasers / 8) return true;
  }
  return false;
}

// Ground flags, I r^2, the candidate mask and the ground samples: everything before the
// neighbourhood loop. Writes into `g`, reusing its memory; entries of g.local that are not
// computed are stale.
void prepare(const io::Scan& scan, const ExtractionConfig& config, RangeImage& image, FrameGeometry& g) {
  if (scan.has_times() && scan.times.size() != scan.points.size()) {
    throw InputError("scan has " + std::to_string(scan.points.size()) + " points but " +
                     std::to_string(scan.times.size()) + " per-point times");
  }
  build_range_image(scan, config.image, image);
  const std::size_t n = scan.points.size();
  g.ring_ordered = image.ring_ordered;
  // Elevation-bin rows are not lasers: only scan-order rings name the laser. Counted from the
  // bottom: a ring without any return is one looking at the sky, so the top rings come and go
  // from frame to frame while the lowest (on the road around the car) are always there. A scan
  // with more rings than a multi-beam lidar has (16, 32, 64, 128) had a ring split in two, which
  // shifts every laser above the split: its lasers are unknown (the simulated HDL-64E gives 65 in
  // about one frame of ten in some worlds).
  if (image.ring_ordered && plausible_laser_count(image.rows)) {
    g.laser.resize(n);
    for (std::size_t i = 0; i < n; ++i) g.laser[i] = static_cast<std::uint16_t>(image.rows - 1 - image.row[i]);
  } else {
    g.laser.clear();
  }
  g.ground_points = 0;
  segment_ground(scan, image, config.ground, g.ground);
  g.normalized_intensity.resize(n);
  g.computed.resize(n);
  g.local.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = image.range[i];
    g.normalized_intensity[i] = scan.points[i].reflectance * r * r;
    g.ground_points += g.ground[i];
    const bool candidate = g.ground[i] == 0U || static_cast<double>(g.normalized_intensity[i]) > config.eps_intensity;
    g.computed[i] = (image.valid[i] != 0U && candidate) ? kComputed : 0;
  }
  g.ground_samples.clear();
  if (config.ground_samples.count <= 0) return;
  // Bright ground points are keypoints already; the others were not computed.
  auto& candidates = t_sample_candidates;
  candidates.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    candidates[i] = (g.ground[i] != 0U && image.valid[i] != 0U && g.computed[i] == 0U) ? 1 : 0;
  }
  detail::sample_ground(scan, candidates, config.ground_samples, g.ground_samples);
  for (const std::uint32_t i : g.ground_samples) g.computed[i] = kComputedSample;
}

// Normals are only needed for points that will be kept, so the eigenvectors are computed only
// for bright points and for points whose planarity passes eps_p (a few percent of candidates).
void compute_range(const detail::NeighbourFinder& finder, FrameGeometry& g, std::size_t begin, std::size_t end,
                   const io::Scan& scan, const ExtractionConfig& config) {
  std::vector<Eigen::Vector3f> buffer(finder.capacity());
  std::vector<std::uint32_t> scratch(finder.capacity());
  for (std::size_t i = begin; i < end; ++i) {
    if (g.computed[i] != kComputed) continue;
    const std::size_t count = finder.gather(i, buffer.data(), scratch);
    const auto& p = scan.points[i];
    const Eigen::Vector3f q(p.x, p.y, p.z);
    const bool bright = static_cast<double>(g.normalized_intensity[i]) > config.eps_intensity;
    LocalGeometry local = local_geometry(buffer.data(), count, q, Eigen::Vector3f::Zero(), bright);
    if (!bright && local.valid && static_cast<double>(local.planarity) > config.eps_planarity) {
      local = local_geometry(buffer.data(), count, q, Eigen::Vector3f::Zero(), true);
    }
    g.local[i] = local;
  }
}

// The ground samples, with their own neighbour distance: beyond about 15 m the rings on the
// road are more than the default 1 m apart, and a normal needs neighbours on two rings.
void compute_samples(const io::Scan& scan, const RangeImage& image, const ExtractionConfig& config, FrameGeometry& g) {
  if (g.ground_samples.empty()) return;
  ExtractionConfig wide = config;
  wide.max_neighbour_distance = std::max(config.max_neighbour_distance, config.ground_samples.max_neighbour_distance);
  const detail::NeighbourFinder finder(scan, image, wide);
  std::vector<Eigen::Vector3f> buffer(finder.capacity());
  std::vector<std::uint32_t> scratch(finder.capacity());
  for (const std::uint32_t i : g.ground_samples) {
    const std::size_t count = finder.gather(i, buffer.data(), scratch);
    const auto& p = scan.points[i];
    g.local[i] = local_geometry(buffer.data(), count, Eigen::Vector3f(p.x, p.y, p.z), Eigen::Vector3f::Zero(), true);
  }
}

// One image per thread, reused from frame to frame.
thread_local RangeImage t_image;
// Workspace of extract_keypoints on this thread.
thread_local FrameGeometry t_geometry;

}  // namespace

void compute_geometry(const io::Scan& scan, const ExtractionConfig& config, FrameGeometry& g) {
  prepare(scan, config, t_image, g);
  const detail::NeighbourFinder finder(scan, t_image, config);
  compute_range(finder, g, 0, scan.points.size(), scan, config);
  compute_samples(scan, t_image, config, g);
}

FrameGeometry compute_geometry(const io::Scan& scan, const ExtractionConfig& config) {
  FrameGeometry g;
  compute_geometry(scan, config, g);
  return g;
}

void compute_geometry_parallel(const io::Scan& scan, const ExtractionConfig& config, FrameGeometry& g) {
  // Own image, not the thread's: while this thread waits in parallel_for it could otherwise run
  // another frame's extraction that reuses the same thread-local buffers. isolate() keeps it to
  // the chunks of this loop.
  RangeImage image;
  prepare(scan, config, image, g);
  const detail::NeighbourFinder finder(scan, image, config);
  // Every point's result depends only on the (read-only) scan and image, so any split gives
  // the same numbers as the serial loop.
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, scan.points.size(), 4096),
        [&](const tbb::blocked_range<std::size_t>& r) { compute_range(finder, g, r.begin(), r.end(), scan, config); });
  });
  compute_samples(scan, image, config, g);
}

FrameGeometry compute_geometry_parallel(const io::Scan& scan, const ExtractionConfig& config) {
  FrameGeometry g;
  compute_geometry_parallel(scan, config, g);
  return g;
}

KeypointCloud select_keypoints(const io::Scan& scan, const FrameGeometry& g, const Thresholds& t) {
  KeypointCloud cloud;
  const std::size_t n = scan.points.size();
  cloud.input_points = n;
  cloud.ground_points = g.ground_points;
  cloud.has_times = scan.has_times();
  for (std::size_t i = 0; i < n; ++i) {
    const bool bright = static_cast<double>(g.normalized_intensity[i]) > t.eps_intensity;
    const LocalGeometry& local = g.local[i];
    const bool has_geometry = g.computed[i] != 0U && local.valid;
    const bool planar = has_geometry && static_cast<double>(local.planarity) > t.eps_planarity;
    const bool ground = g.ground[i] != 0U;
    // Every valid point that could be kept was computed (prepare); the others are closer than
    // min_range and never kept.
    if (g.computed[i] == 0U || !(bright || (planar && !ground))) continue;
    const auto& p = scan.points[i];
    Keypoint kp;
    kp.position = Eigen::Vector3f(p.x, p.y, p.z);
    const float r = kp.position.norm();
    if (has_geometry && local.has_normal) {
      kp.normal = local.normal;
      kp.planarity = local.planarity;
    } else if (r > 0.0F) {
      kp.normal = -kp.position / r;  // no neighbourhood: face the sensor
    }
    kp.normalized_intensity = g.normalized_intensity[i];
    kp.time = cloud.has_times ? scan.times[i] : 0.0F;
    kp.flags = static_cast<std::uint8_t>((planar ? kPlanar : 0) | (bright ? kIntensity : 0) | (ground ? kGround : 0));
    kp.index = static_cast<std::uint32_t>(i);
    if (!g.laser.empty()) kp.laser = g.laser[i];
    cloud.points.push_back(kp);
  }
  // After the paper's keypoints, so those stay a prefix identical to the cloud without samples.
  for (const std::uint32_t i : g.ground_samples) {
    const LocalGeometry& local = g.local[i];
    if (!(local.valid && local.has_normal && static_cast<double>(local.planarity) > t.eps_planarity)) continue;
    const auto& p = scan.points[i];
    Keypoint kp;
    kp.position = Eigen::Vector3f(p.x, p.y, p.z);
    kp.normal = local.normal;
    kp.planarity = local.planarity;
    kp.normalized_intensity = g.normalized_intensity[i];
    kp.time = cloud.has_times ? scan.times[i] : 0.0F;
    kp.flags = static_cast<std::uint8_t>(kPlanar | kGround | kGroundSample);
    kp.index = i;
    if (!g.laser.empty()) kp.laser = g.laser[i];
    cloud.points.push_back(kp);
  }
  return cloud;
}

KeypointCloud extract_keypoints(const io::Scan& scan, const ExtractionConfig& config) {
  compute_geometry(scan, config, t_geometry);
  return select_keypoints(scan, t_geometry, config.thresholds());
}

KeypointCloud extract_keypoints_parallel(const io::Scan& scan, const ExtractionConfig& config) {
  return select_keypoints(scan, compute_geometry_parallel(scan, config), config.thresholds());
}

}  // namespace debias::cloud
