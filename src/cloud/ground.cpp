#include "debias/cloud/ground.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace debias::cloud {

std::vector<std::uint8_t> segment_ground(const io::Scan& scan, const RangeImage& image, const GroundConfig& config) {
  std::vector<std::uint8_t> ground;
  segment_ground(scan, image, config, ground);
  return ground;
}

void segment_ground(const io::Scan& scan, const RangeImage& image, const GroundConfig& config,
                    std::vector<std::uint8_t>& ground) {
  const std::size_t n = scan.points.size();
  ground.assign(n, 0);
  const float slope = std::tan(config.max_slope_deg * std::numbers::pi_v<float> / 180.0F);
  // Walk every point of each column, not only the pixel owners, so collisions are classified
  // too: bucket point indices by column, ordered by row from the bottom, then scan order.
  // Scratch reused across calls on this thread (fresh buffers cost page faults).
  thread_local std::vector<std::uint32_t> count, order, row_count, by_row, fill;
  count.assign(static_cast<std::size_t>(image.columns) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (image.valid[i] != 0U) ++count[image.column[i] + 1U];
  }
  for (int c = 0; c < image.columns; ++c) count[static_cast<std::size_t>(c) + 1] += count[static_cast<std::size_t>(c)];
  order.resize(count.back());
  {
    // Fill by descending row (bottom first) with a counting pass over rows.
    row_count.assign(static_cast<std::size_t>(image.rows) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (image.valid[i] != 0U) ++row_count[static_cast<std::size_t>(image.rows - 1 - image.row[i]) + 1];
    }
    for (int r = 0; r < image.rows; ++r)
      row_count[static_cast<std::size_t>(r) + 1] += row_count[static_cast<std::size_t>(r)];
    by_row.resize(row_count.back());
    for (std::size_t i = 0; i < n; ++i) {
      if (image.valid[i] != 0U)
        by_row[row_count[static_cast<std::size_t>(image.rows - 1 - image.row[i])]++] = static_cast<std::uint32_t>(i);
    }
    fill.assign(count.begin(), count.end() - 1);
    for (const auto i : by_row) order[fill[image.column[i]]++] = i;
  }
  for (int c = 0; c < image.columns; ++c) {
    float rho_g = 0.0F;
    float z_g = -config.sensor_height;
    for (std::uint32_t k = count[static_cast<std::size_t>(c)]; k < count[static_cast<std::size_t>(c) + 1]; ++k) {
      const auto& p = scan.points[order[k]];
      const float rho = std::sqrt(p.x * p.x + p.y * p.y);
      const float run = std::max(0.0F, rho - rho_g);
      if (std::fabs(p.z - z_g) <= slope * run + config.step_tolerance) {
        ground[order[k]] = 1;
        if (rho > rho_g) {
          rho_g = rho;
          z_g = p.z;
        }
      }
    }
  }
}

}  // namespace debias::cloud
