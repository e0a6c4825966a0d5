#include "debias/map/build.hpp"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace debias::map {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

std::vector<BuiltMap> build_maps(const BuildConfig& config, std::size_t frames, const FrameLoader& load,
                                 const std::vector<NamedTrajectory>& trajectories,
                                 const std::function<void(std::size_t, std::size_t)>& progress) {
  config.map.validate();
  for (const auto& t : trajectories) {
    if (t.T_w_s.size() < frames) {
      throw std::invalid_argument("map: trajectory '" + t.name + "' has " + std::to_string(t.T_w_s.size()) +
                                  " poses for " + std::to_string(frames) + " frames");
    }
  }
  std::vector<BuiltMap> maps;
  for (const auto& t : trajectories) {
    maps.push_back({OccupancyMap(config.map), {}, {}});
    maps.back().quality.name = t.name;
  }
  const std::size_t k = std::max<std::size_t>(1, config.every_kth_frame);
  std::vector<std::size_t> order;
  for (std::size_t f = 0; f < frames; f += k) order.push_back(f);

  const auto t0 = std::chrono::steady_clock::now();
  std::size_t stride = 0;
  const std::size_t batch = std::max<std::size_t>(1, config.batch);
  std::vector<std::vector<Eigen::Vector3f>> scans(batch);
  for (std::size_t start = 0; start < order.size(); start += batch) {
    const std::size_t n = std::min(batch, order.size() - start);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { scans[i] = load(order[start + i]); });
    if (stride == 0) {
      const double want = static_cast<double>(scans[0].size()) * static_cast<double>(order.size());
      stride = std::max<std::size_t>(
          1, static_cast<std::size_t>(
                 std::ceil(want / static_cast<double>(std::max<std::size_t>(1, config.cloud_budget)))));
    }
    // Trajectories are independent maps; the scans go into each in frame order.
    tbb::parallel_for(std::size_t{0}, maps.size(), [&](std::size_t m) {
      for (std::size_t i = 0; i < n; ++i) {
        const geometry::Mat4& T = trajectories[m].T_w_s[order[start + i]];
        maps[m].map.insert(scans[i], T);
        append_world_points(scans[i], T, stride, config.map.min_range, config.map.max_range, maps[m].cloud);
      }
    });
    if (progress) progress(start + n, order.size());
  }
  const double secs = since(t0);
  for (auto& m : maps) {
    m.quality.insert_seconds = secs;
    m.quality.cloud_stride = std::max<std::size_t>(1, stride);
  }
  return maps;
}

void evaluate(BuiltMap& built, const EntropyConfig& entropy) {
  built.quality.stats = built.map.stats();
  const auto t0 = std::chrono::steady_clock::now();
  built.quality.entropy = mean_map_entropy(built.cloud, entropy);
  built.quality.entropy_seconds = since(t0);
  built.quality.cloud_points = built.cloud.size();
}

}  // namespace debias::map
