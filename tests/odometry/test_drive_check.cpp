// The drive-level check of drive_check.hpp: the median skips frame 0, and the warning names the
// sequence and its median below the threshold, and stays empty at or above it.
#include <gtest/gtest.h>

#include <cmath>

#include "debias/odometry/drive_check.hpp"

namespace debias::odometry {
namespace {

TEST(DriveCheck, MedianSkipsTheFirstFrame) {
  // Frame 0 has no map, so its fraction (0) must not pull the median down.
  EXPECT_DOUBLE_EQ(median_inlier_fraction({0.0, 0.8, 0.7, 0.9}), 0.8);
  EXPECT_DOUBLE_EQ(median_inlier_fraction({0.0, 0.6, 0.7}), 0.65);
  EXPECT_TRUE(std::isnan(median_inlier_fraction({0.0})));
  EXPECT_TRUE(std::isnan(median_inlier_fraction({})));
}

TEST(DriveCheck, WarnsOnlyBelowTheThreshold) {
  const std::string lost = lost_drive_warning("04", 0.56);
  EXPECT_NE(lost.find("sequence 04"), std::string::npos) << lost;
  EXPECT_NE(lost.find("0.56"), std::string::npos) << lost;
  EXPECT_TRUE(lost_drive_warning("04", kLostInlierFraction).empty());
  EXPECT_TRUE(lost_drive_warning("07", 0.78).empty());
  EXPECT_TRUE(lost_drive_warning("07", std::nan("")).empty());
}

}  // namespace
}  // namespace debias::odometry
