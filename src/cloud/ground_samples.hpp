#pragma once
// Internal: the even x-y sample of ground points behind ExtractionConfig::ground_samples.
#include <cstdint>
#include <vector>

#include "debias/cloud/extract.hpp"

namespace debias::cloud::detail {

/// Ascending indices of at most config.count points among those with candidate[i] != 0 and
/// x-y distance below config.max_range: the point nearest the centre of each occupied cell of a
/// square x-y grid, the cell size chosen so that about config.count cells are occupied; if more
/// are, an evenly strided subset of them (in the order the cells were first reached). Empty when
/// config.count <= 0. Deterministic; reuses thread-local memory.
void sample_ground(const io::Scan& scan, const std::vector<std::uint8_t>& candidate, const GroundSampleConfig& config,
                   std::vector<std::uint32_t>& out);

}  // namespace debias::cloud::detail
