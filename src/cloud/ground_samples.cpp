#include "ground_samples.hpp"

#include <algorithm>
#include <cmath>

namespace debias::cloud::detail {
namespace {

// Grid side in cells, at most: bounds the memory (kMaxSide^2 cells) and the finest cell.
constexpr int kMaxSide = 512;
// Cell size of the first pass, which only measures how much ground there is.
constexpr float kProbeCell = 1.0F;

struct Candidate {
  float x, y;
  std::uint32_t index;
};

struct Grid {
  std::vector<std::int32_t> best;      // candidate slot per cell, -1 = empty
  std::vector<float> distance;         // squared distance of that candidate to the cell centre
  std::vector<std::uint32_t> touched;  // occupied cells in the order first reached
};

thread_local std::vector<Candidate> t_candidates;
thread_local Grid t_grid;

// One point per occupied cell of size `cell` over [-range, range)^2; fills grid.touched.
void bin(const std::vector<Candidate>& candidates, float range, float cell, Grid& grid) {
  const int side = std::min(kMaxSide, static_cast<int>(std::ceil(2.0F * range / cell)));
  const auto cells = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
  if (grid.best.size() < cells) {
    grid.best.assign(cells, -1);
    grid.distance.assign(cells, 0.0F);
  }
  for (const std::uint32_t c : grid.touched) grid.best[c] = -1;
  grid.touched.clear();
  for (std::size_t j = 0; j < candidates.size(); ++j) {
    const float u = (candidates[j].x + range) / cell;
    const float v = (candidates[j].y + range) / cell;
    const int ix = std::clamp(static_cast<int>(u), 0, side - 1);
    const int iy = std::clamp(static_cast<int>(v), 0, side - 1);
    const float du = u - (static_cast<float>(ix) + 0.5F);
    const float dv = v - (static_cast<float>(iy) + 0.5F);
    const float d = du * du + dv * dv;
    const auto c = static_cast<std::uint32_t>(iy * side + ix);
    if (grid.best[c] < 0) {
      grid.touched.push_back(c);
    } else if (!(d < grid.distance[c])) {
      continue;
    }
    grid.best[c] = static_cast<std::int32_t>(j);
    grid.distance[c] = d;
  }
}

}  // namespace

void sample_ground(const io::Scan& scan, const std::vector<std::uint8_t>& candidate, const GroundSampleConfig& config,
                   std::vector<std::uint32_t>& out) {
  out.clear();
  if (config.count <= 0 || !(config.max_range > 0.0F)) return;
  auto& candidates = t_candidates;
  candidates.clear();
  const float r2 = config.max_range * config.max_range;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (candidate[i] == 0U) continue;
    const auto& p = scan.points[i];
    if (p.x * p.x + p.y * p.y < r2) candidates.push_back({p.x, p.y, static_cast<std::uint32_t>(i)});
  }
  if (candidates.empty()) return;
  // The occupied area measured at the probe cell size sets the cell size that gives about
  // `count` occupied cells. Finer cells leave holes in sparse (far) ground, so the second pass
  // occupies fewer cells than the estimate; it is not iterated further.
  Grid& grid = t_grid;
  const float finest = 2.0F * config.max_range / static_cast<float>(kMaxSide);
  bin(candidates, config.max_range, std::max(kProbeCell, finest), grid);
  const auto count = static_cast<std::size_t>(config.count);
  const float probe = std::max(kProbeCell, finest);
  const float cell =
      std::max(finest, probe * std::sqrt(static_cast<float>(grid.touched.size()) / static_cast<float>(count)));
  bin(candidates, config.max_range, cell, grid);
  const std::size_t occupied = grid.touched.size();
  const std::size_t keep = std::min(count, occupied);
  out.reserve(keep);
  for (std::size_t j = 0; j < keep; ++j) {
    const std::uint32_t c = grid.touched[j * occupied / keep];
    out.push_back(candidates[static_cast<std::size_t>(grid.best[c])].index);
  }
  std::sort(out.begin(), out.end());
}

}  // namespace debias::cloud::detail
