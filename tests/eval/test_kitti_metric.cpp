// The KITTI metric against published numbers, the devkit's segment counts and a hand computation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "debias/base/error.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/io/kitti.hpp"
#include "shared_data.hpp"

namespace {

namespace fs = std::filesystem;
using debias::eval::evaluate_sequence;
using debias::eval::MetricOptions;
using debias::geometry::Mat4;
using debias::geometry::Trajectory;

const fs::path kData = DEBIAS_DATA_DIR;
const fs::path kRef = kData / "reference-trajectories";

struct Published {
  std::string gt, result;
  double t_err_pct, r_err_deg_per_m;
  std::size_t segments;
};

class PublishedScores : public ::testing::TestWithParam<Published> {};

TEST_P(PublishedScores, ReproducesFourSignificantDigits) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Published& p = GetParam();
  const auto m =
      evaluate_sequence(p.result, debias::io::read_poses(kData / p.gt), debias::io::read_poses(kRef / p.result))
          .metrics;
  EXPECT_EQ(m.segments, p.segments);
  // The reference prints 4 decimals (4-5 significant digits): agree to half the last digit.
  EXPECT_NEAR(m.t_err_pct, p.t_err_pct, 0.00005) << m.t_err_pct;
  // The reference prints deg/m with 4 decimals: 0.0040 means [0.00395, 0.00405).
  EXPECT_NEAR(m.r_err_deg_per_100m / 100.0, p.r_err_deg_per_m, 0.00005) << m.r_err_deg_per_100m;
}

INSTANTIATE_TEST_SUITE_P(ReferenceTrajectories, PublishedScores,
                         ::testing::Values(Published{"reference-trajectories/ground_truth_pose_06.txt",
                                                     "data_06_pred.txt", 0.3373, 0.0008, 570},
                                           Published{"reference-trajectories/ground_truth_pose_01.txt",
                                                     "data_01_pred.txt", 1.5382, 0.0040, 676},
                                           Published{"kitti-gt/poses/09.txt", "data_09_pred.txt", 0.7780, 0.0038, 958}),
                         [](const auto& info) { return "seq" + info.param.result.substr(5, 2); });

TEST(KittiMetric, SegmentCountsOfKittiGroundTruth) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const std::size_t expected[] = {3283, 676, 3453, 184, 43, 1806, 570, 317, 2813, 958, 464};
  for (int seq = 0; seq <= 10; ++seq) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%02d", seq);
    const std::string name = buf;
    const Trajectory gt = debias::io::read_poses(kData / "kitti-gt" / "poses" / (name + ".txt"));
    const auto m = evaluate_sequence(name, gt, gt).metrics;
    EXPECT_EQ(m.segments, expected[seq]) << "sequence " << name;
    EXPECT_EQ(m.frames, gt.size());
    EXPECT_NEAR(m.t_err_pct, 0.0, 1e-9) << name;
    EXPECT_NEAR(m.r_err_deg_per_100m, 0.0, 1e-4) << name;  // acos near 1 is only ~1e-8 accurate
    EXPECT_NEAR(m.rpe_t_cm, 0.0, 1e-9) << name;
  }
}

// Straight line along z at 1 m per frame, 301 frames; the result runs 2 % long and yaws.
TEST(KittiMetric, HandComputedStraightLine) {
  Trajectory gt, result;
  const double yaw_rate = 0.001;  // rad per frame about the camera y axis
  Mat4 R = Mat4::Identity();
  for (int k = 0; k <= 300; ++k) {
    Mat4 G = Mat4::Identity();
    G(2, 3) = k;
    gt.push_back(G);
    result.push_back(R);
    Mat4 step = Mat4::Identity();
    step.block<3, 3>(0, 0) = Eigen::AngleAxisd(yaw_rate, Eigen::Vector3d::UnitY()).toRotationMatrix();
    step(2, 3) = 1.02;
    R = R * step;
  }
  MetricOptions opt;
  opt.lengths = {100};
  const auto s = evaluate_sequence("line", gt, result, opt);
  // dist(i) = i; the first frame with dist > a + 100 is a + 101, so a = 0, 10, ..., 190: 20
  // segments of 101 frames.
  ASSERT_EQ(s.segments.size(), 20u);
  EXPECT_EQ(s.segments[0].last_frame, 101);
  // Over 101 steps the result turns by 0.101 rad: r_err = 0.101 / 100 rad/m for every segment.
  EXPECT_NEAR(s.metrics.r_err_deg_per_100m, 0.101 * 180.0 / std::numbers::pi, 1e-9);
  // Delta_result: arc of n = 101 steps of 1.02 m turning by w = 0.001 per step; the error pose is
  // Delta_result^-1 Delta_gt, whose translation norm equals |p_gt - p_res| rotated, i.e.
  // |t_res - t_gt| with t_gt = (0, 0, 101): compute the arc end point by hand.
  double x = 0, z = 0, th = 0;
  for (int i = 0; i < 101; ++i) {
    // R_{k+1} = R_k step: the step's translation is taken in frame k, before its rotation.
    x += 1.02 * std::sin(th);
    z += 1.02 * std::cos(th);
    th += yaw_rate;
  }
  const double expected_t = std::hypot(x, z - 101.0) / 100.0;
  EXPECT_NEAR(s.metrics.t_err_pct, 100.0 * expected_t, 1e-9);
  // One-frame RPE: |(1.02 - 1) z| = 2 cm, rotation 0.001 rad.
  EXPECT_NEAR(s.metrics.rpe_t_cm, 2.0, 1e-9);
  EXPECT_NEAR(s.metrics.rpe_r_deg, 0.001 * 180.0 / std::numbers::pi, 1e-9);
  EXPECT_EQ(s.metrics.rpe_pairs, 300u);
}

TEST(KittiMetric, PoolIsSegmentWeightedAndMeanIsLabelledSeparately) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  const Trajectory gt06 = debias::io::read_poses(kRef / "ground_truth_pose_06.txt");
  const Trajectory gt01 = debias::io::read_poses(kRef / "ground_truth_pose_01.txt");
  const auto s06 = evaluate_sequence("06", gt06, debias::io::read_poses(kRef / "data_06_pred.txt"));
  const auto s01 = evaluate_sequence("01", gt01, debias::io::read_poses(kRef / "data_01_pred.txt"));
  const auto totals = debias::eval::pool({s06, s01});
  const double n06 = 570, n01 = 676;
  EXPECT_EQ(totals.pooled.segments, 570u + 676u);
  EXPECT_NEAR(totals.pooled.t_err_pct, (n06 * s06.metrics.t_err_pct + n01 * s01.metrics.t_err_pct) / (n06 + n01),
              1e-12);
  EXPECT_NEAR(totals.mean_of_sequences.t_err_pct, 0.5 * (s06.metrics.t_err_pct + s01.metrics.t_err_pct), 1e-12);
  std::size_t per_length_segments = 0;
  for (const auto& l : totals.per_length) per_length_segments += l.segments;
  EXPECT_EQ(per_length_segments, totals.pooled.segments);
  EXPECT_EQ(totals.pooled.frames, gt06.size() + gt01.size());
}

TEST(KittiMetric, ShortSnippetHasRpeButNoSegments) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const Trajectory gt = debias::io::read_poses(kData / "kitti-snippets" / "poses" / "00.txt");
  const auto m = evaluate_sequence("00", gt, gt).metrics;
  EXPECT_EQ(m.segments, 0u);
  EXPECT_TRUE(std::isnan(m.t_err_pct));
  EXPECT_EQ(m.rpe_pairs, gt.size() - 1);
  EXPECT_NEAR(m.rpe_t_cm, 0.0, 1e-9);
}

TEST(KittiMetric, DifferentLengthsAreInputErrorsNamingTheSequence) {
  Trajectory a(5, Mat4::Identity()), b(4, Mat4::Identity());
  try {
    evaluate_sequence("07", a, b);
    FAIL() << "expected InputError";
  } catch (const debias::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("07"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

// data_06_eval_06_error.txt holds the reference tool's per-segment errors, in the devkit's
// saveSequenceErrors layout: first_frame r_err(rad/m) t_err(m/m) length speed.
TEST(KittiMetric, PerSegmentErrorsMatchTheReferenceErrorFile) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  const auto s = evaluate_sequence("06", debias::io::read_poses(kRef / "ground_truth_pose_06.txt"),
                                   debias::io::read_poses(kRef / "data_06_pred.txt"));
  std::FILE* f = std::fopen((kRef / "data_06_eval_06_error.txt").c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::size_t i = 0;
  int first = 0;
  double r = 0, t = 0, len = 0, speed = 0;
  while (std::fscanf(f, "%d %lf %lf %lf %lf", &first, &r, &t, &len, &speed) == 5) {
    ASSERT_LT(i, s.segments.size());
    const auto& e = s.segments[i++];
    EXPECT_EQ(e.first_frame, first) << "row " << i;
    EXPECT_EQ(e.length_m, len) << "row " << i;
    EXPECT_NEAR(e.t_err, t, 1e-9 + 1e-7 * t) << "row " << i;
    EXPECT_NEAR(e.r_err, r, 1e-9) << "row " << i;
    EXPECT_NEAR(e.speed, speed, 1e-9 * speed) << "row " << i;
  }
  std::fclose(f);
  EXPECT_EQ(i, s.segments.size());
}

// The devkit keeps path lengths in single precision. On kitti-gt 06 two segments end within
// float rounding of dist(a) + L, and there float picks the next frame: the devkit's answer.
TEST(KittiMetric, FloatDistancesReproduceTheDevkitAtSegmentBoundaries) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  MetricOptions dbl;
  dbl.float_distances = false;
  const Trajectory gt = debias::io::read_poses(kData / "kitti-gt" / "poses" / "06.txt");
  const auto a = debias::eval::sequence_segment_errors(gt, gt);
  const auto b = debias::eval::sequence_segment_errors(gt, gt, dbl);
  ASSERT_EQ(a.size(), b.size());
  std::vector<std::tuple<int, double, int, int>> differ;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].last_frame != b[i].last_frame)
      differ.emplace_back(a[i].first_frame, a[i].length_m, a[i].last_frame, b[i].last_frame);
  const std::vector<std::tuple<int, double, int, int>> expected{{360, 500.0, 785, 784}, {460, 300.0, 719, 718}};
  EXPECT_EQ(differ, expected);
}

}  // namespace
