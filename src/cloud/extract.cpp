#include "debias/cloud/extract.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "neighbours.hpp"

namespace debias::cloud {
namespace {

// Ground flags, I r^2 and the candidate mask: everything before the neighbourhood loop.
FrameGeometry prepare(const io::Scan& scan, const ExtractionConfig& config, RangeImage& image) {
  image = build_range_image(scan, config.image);
  FrameGeometry g;
  const std::size_t n = scan.points.size();
  g.ring_ordered = image.ring_ordered;
  g.ground = segment_ground(scan, image, config.ground);
  g.normalized_intensity.resize(n);
  g.computed.assign(n, 0);
  g.local.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = image.range[i];
    g.normalized_intensity[i] = scan.points[i].reflectance * r * r;
    g.ground_points += g.ground[i];
    const bool candidate = g.ground[i] == 0U || static_cast<double>(g.normalized_intensity[i]) > config.eps_intensity;
    g.computed[i] = (image.valid[i] != 0U && candidate) ? 1 : 0;
  }
  return g;
}

void compute_range(const detail::NeighbourFinder& finder, FrameGeometry& g, std::size_t begin, std::size_t end,
                   const io::Scan& scan) {
  std::vector<Eigen::Vector3f> buffer(finder.capacity());
  std::vector<std::size_t> scratch(finder.capacity());
  for (std::size_t i = begin; i < end; ++i) {
    if (g.computed[i] == 0U) continue;
    const std::size_t count = finder.gather(i, buffer.data(), scratch);
    const auto& p = scan.points[i];
    g.local[i] = local_geometry(buffer.data(), count, Eigen::Vector3f(p.x, p.y, p.z));
  }
}

}  // namespace

FrameGeometry compute_geometry(const io::Scan& scan, const ExtractionConfig& config) {
  RangeImage image;
  FrameGeometry g = prepare(scan, config, image);
  const detail::NeighbourFinder finder(scan, image, config);
  compute_range(finder, g, 0, scan.points.size(), scan);
  return g;
}

FrameGeometry compute_geometry_parallel(const io::Scan& scan, const ExtractionConfig& config) {
  RangeImage image;
  FrameGeometry g = prepare(scan, config, image);
  const detail::NeighbourFinder finder(scan, image, config);
  // Every point's result depends only on the (read-only) scan and image, so any split gives
  // the same numbers as the serial loop.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, scan.points.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) { compute_range(finder, g, r.begin(), r.end(), scan); });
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
    if (has_geometry) {
      kp.normal = local.normal;
      kp.planarity = local.planarity;
    } else if (r > 0.0F) {
      kp.normal = -kp.position / r;  // no neighbourhood: face the sensor
    }
    kp.normalized_intensity = g.normalized_intensity[i];
    kp.time = cloud.has_times ? scan.times[i] : 0.0F;
    kp.flags = static_cast<std::uint8_t>((planar ? kPlanar : 0) | (bright ? kIntensity : 0) | (ground ? kGround : 0));
    kp.index = static_cast<std::uint32_t>(i);
    cloud.points.push_back(kp);
  }
  return cloud;
}

KeypointCloud extract_keypoints(const io::Scan& scan, const ExtractionConfig& config) {
  return select_keypoints(scan, compute_geometry(scan, config), config.thresholds());
}

KeypointCloud extract_keypoints_parallel(const io::Scan& scan, const ExtractionConfig& config) {
  return select_keypoints(scan, compute_geometry_parallel(scan, config), config.thresholds());
}

}  // namespace debias::cloud
