#pragma once
// Ground segmentation on the range image, robust to slopes.
#include <cstdint>
#include <vector>

#include "debias/cloud/range_image.hpp"
#include "debias/io/scan.hpp"

namespace debias::cloud {

struct GroundConfig {
  float sensor_height = 1.73F;   ///< metres above the ground (KITTI's Velodyne)
  float max_slope_deg = 10.0F;   ///< steepest ground slope between consecutive ground returns
  float step_tolerance = 0.05F;  ///< metres of height noise allowed on top of the slope
};

/// Per-point ground flag (1 = ground).
///
/// Each image column is walked from the lowest ring upward (away from the vehicle). A return at
/// horizontal distance rho and height z is ground when, relative to the last ground return
/// (rho_g, z_g) of the column -- initially the point below the sensor, (0, -sensor_height) --
/// |z - z_g| <= tan(max_slope) (rho - rho_g) + step_tolerance. Comparing with the last ground
/// return, not the previous return, lets the road continue behind a car or a curb, and the
/// local (not global) reference makes ramps and hills ground. Points farther than the last
/// ground return but too high (cars, walls, trees) are not ground.
std::vector<std::uint8_t> segment_ground(const io::Scan& scan, const RangeImage& image,
                                         const GroundConfig& config = {});
/// Same, writing into `ground` (resized to the scan) and reusing its memory.
void segment_ground(const io::Scan& scan, const RangeImage& image, const GroundConfig& config,
                    std::vector<std::uint8_t>& ground);

}  // namespace debias::cloud
