#include <cmath>
#include <string>

#include "debias/base/error.hpp"
#include "debias/cloud/extract.hpp"

namespace debias::cloud {

void validate(const ExtractionConfig& c) {
  auto fail = [](const std::string& what) { throw InputError("extraction config: " + what); };
  if (c.k < 3) fail("k must be >= 3 (a covariance needs 3 points), got " + std::to_string(c.k));
  if (c.ring_window < 0) fail("ring_window must be >= 0");
  if (c.column_window < 1) fail("column_window must be >= 1");
  if (c.min_rings < 1 || c.min_rings > 2 * c.ring_window + 1) fail("min_rings must be in [1, 2 ring_window + 1]");
  if (!(c.max_neighbour_distance > 0.0F)) fail("max_neighbour_distance must be > 0");
  if (std::isnan(c.eps_intensity) || std::isnan(c.eps_planarity)) fail("thresholds must not be NaN");
  if (c.image.columns < 16 || c.image.columns > 65535) fail("image.columns must be in [16, 65535]");
  if (c.image.fallback_rows < 1 || c.image.fallback_rows > 65535) fail("image.fallback_rows must be in [1, 65535]");
  if (!(c.ground.max_slope_deg >= 0.0F && c.ground.max_slope_deg < 90.0F))
    fail("ground.max_slope_deg must be in [0, 90)");
  if (!(c.ground.step_tolerance >= 0.0F)) fail("ground.step_tolerance must be >= 0");
  if (c.ground_samples.count < 0) fail("ground_samples.count must be >= 0");
  if (!(c.ground_samples.max_range > 0.0F)) fail("ground_samples.max_range must be > 0");
  if (!(c.ground_samples.max_neighbour_distance > 0.0F)) fail("ground_samples.max_neighbour_distance must be > 0");
}

}  // namespace debias::cloud
