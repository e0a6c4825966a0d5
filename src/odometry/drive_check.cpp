#include "debias/odometry/drive_check.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "debias/base/median.hpp"

namespace debias::odometry {

double median_inlier_fraction(const std::vector<double>& per_frame) {
  if (per_frame.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  return base::median(std::vector<double>(per_frame.begin() + 1, per_frame.end()));
}

std::string lost_drive_warning(const std::string& sequence, double median) {
  if (!(median < kLostInlierFraction)) return {};
  return fmt::format(
      "the odometry of sequence {} is likely lost: its median inlier fraction is {:.2f}, below {:.2f} (drives "
      "registered to their own map have about 0.75 or more); its trajectory should not be trusted",
      sequence, median, kLostInlierFraction);
}

}  // namespace debias::odometry
