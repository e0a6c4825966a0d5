// The check for constant-velocity fills in a ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "debias/eval/ground_truth_check.hpp"
#include "debias/io/kitti.hpp"
#include "shared_data.hpp"

using namespace debias;
using debias::geometry::Mat4;
using debias::geometry::Vec6;

namespace {

// A drive at 8 m/s with a slow turn, each frame's motion perturbed as a GPS/INS trajectory is
// (~0.05 degree, ~1 cm), except frames [fill_begin, fill_end) which repeat one motion exactly.
geometry::Trajectory drive(std::size_t n, std::size_t fill_begin, std::size_t fill_end, double speed = 0.8) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  geometry::Trajectory poses = {Mat4::Identity()};
  const Vec6 base = (Vec6() << 0, 0, speed, 0, 0.002, 0).finished();  // camera frame: z forward
  for (std::size_t k = 1; k < n; ++k) {
    Vec6 step = base;
    const bool in_fill = k - 1 >= fill_begin && k - 1 < fill_end;
    if (!in_fill) {
      for (int d = 0; d < 3; ++d) step(d) += 0.01 * noise(rng);
      for (int d = 3; d < 6; ++d) step(d) += 0.05 * M_PI / 180.0 * noise(rng);
    }
    poses.push_back(poses.back() * geometry::se3_exp(step));
  }
  return poses;
}

}  // namespace

TEST(GroundTruthCheck, FindsAnInsertedFillWithItsBoundsAndNothingElse) {
  // Motions 40..59 are equal: poses 40..60 follow one motion.
  const auto found = eval::find_repeated_motion(drive(200, 40, 60));
  ASSERT_EQ(found.size(), 1U);
  EXPECT_EQ(found[0].first_frame, 40U);
  EXPECT_EQ(found[0].last_frame, 60U);
  EXPECT_TRUE(eval::find_repeated_motion(drive(200, 0, 0)).empty());  // measured everywhere
}

TEST(GroundTruthCheck, AStandingCarIsNotAFill) {
  geometry::Trajectory parked(50, Mat4::Identity());
  EXPECT_TRUE(eval::find_repeated_motion(parked).empty());
  EXPECT_TRUE(eval::find_repeated_motion(drive(100, 0, 100, 0.01)).empty());  // creeping at 0.1 m/s
  EXPECT_EQ(eval::find_repeated_motion(drive(100, 0, 100)).size(), 1U);
}

TEST(GroundTruthCheck, KittiSequence00StartsWithAFillAndSequence01HasNone) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const std::filesystem::path poses = DEBIAS_DATA_DIR "/kitti-gt/poses";
  const auto s00 = eval::find_repeated_motion(io::read_poses(poses / "00.txt"));
  ASSERT_FALSE(s00.empty());
  EXPECT_EQ(s00[0].first_frame, 0U);
  EXPECT_EQ(s00[0].last_frame, 14U);  // as scripts/check_ground_truth.py finds
  EXPECT_TRUE(eval::find_repeated_motion(io::read_poses(poses / "01.txt")).empty());
  const auto s06 = eval::find_repeated_motion(io::read_poses(poses / "06.txt"));
  ASSERT_EQ(s06.size(), 1U);
  EXPECT_EQ(s06[0].first_frame, 2U);
  EXPECT_EQ(s06[0].last_frame, 12U);
}
