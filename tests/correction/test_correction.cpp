// Algorithm 1 and the kappa-window errors on a real KITTI path with a known per-frame bias.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "debias/base/error.hpp"
#include "debias/correction/correction.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/io/kitti.hpp"
#include "shared_data.hpp"

namespace {

namespace fs = std::filesystem;
using debias::correction::apply_correction;
using debias::correction::kappa_window_errors;
using namespace debias::geometry;

const fs::path kGt = fs::path(DEBIAS_DATA_DIR) / "kitti-gt";

struct Fixture {
  Mat4 Tr;
  Trajectory gt;    // T_w_velo
  Trajectory odom;  // every step biased: T_odom(k,k-1) = exp(b^) T_gt(k,k-1)
};

// A z drift of 1 cm and a pitch of 0.03 deg per frame (the kind of bias the paper corrects), plus
// a little of every other DOF so that all six are exercised.
Vec6 bias() {
  Vec6 b;
  b << 0.004, -0.002, 0.01, 0.0002, 0.0005, -0.0003;
  return b;
}

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.Tr = debias::io::read_calib(kGt / "sequences" / "04" / "calib.txt").Tr;
    x.gt = debias::io::camera_to_velodyne(debias::io::read_poses(kGt / "poses" / "04.txt"), x.Tr);
    // KITTI prints 6-7 digits, so its rotations are orthonormal only to ~1e-6; project them so
    // the truth is an exact SE(3) trajectory and 1e-9 comparisons are meaningful.
    for (Mat4& T : x.gt) T = orthonormalize(T);
    const Mat4 B = se3_exp(bias());
    // Paper form T_{k,0}: T_odom(k,0) = B T_gt(k,k-1) T_odom(k-1,0).
    Mat4 T_prev = se3_inverse(x.gt[0]);
    x.odom.push_back(x.gt[0]);
    for (std::size_t k = 1; k < x.gt.size(); ++k) {
      const Mat4 step = se3_inverse(x.gt[k]) * x.gt[k - 1];
      const Mat4 T = B * step * T_prev;
      x.odom.push_back(se3_inverse(T));
      T_prev = T;
    }
    return x;
  }();
  return f;
}

double max_pose_difference(const Trajectory& a, const Trajectory& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return worst;
}

double kitti_t_err(const Fixture& f, const Trajectory& T_w_velo) {
  return debias::eval::evaluate_sequence("04", debias::io::velodyne_to_camera(f.gt, f.Tr),
                                         debias::io::velodyne_to_camera(T_w_velo, f.Tr))
      .metrics.t_err_pct;
}

TEST(KappaWindowErrors, OneFrameErrorOfAConstantBiasIsMinusTheBias) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  const auto xi = kappa_window_errors(f.gt, f.odom, 1);
  ASSERT_EQ(xi.size(), f.gt.size() - 1);
  for (const Vec6& e : xi) EXPECT_LT((e + bias()).norm(), 1e-9);
}

TEST(KappaWindowErrors, RowCountAndIdentityForPerfectOdometry) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  for (int kappa : {1, 5, 20}) {
    const auto xi = kappa_window_errors(f.gt, f.gt, kappa);
    ASSERT_EQ(xi.size(), f.gt.size() - static_cast<std::size_t>(kappa));
    for (const Vec6& e : xi) EXPECT_LT(e.norm(), 1e-9);
  }
}

// Row i must be the window (kappa + i, i): check one row against a direct computation.
TEST(KappaWindowErrors, RowIndexing) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  const int kappa = 7;
  const auto xi = kappa_window_errors(f.gt, f.odom, kappa);
  const std::size_t i = 100, tau = i + kappa;
  const Mat4 gt_rel = se3_inverse(f.gt[tau]) * f.gt[i];
  const Mat4 odom_rel = se3_inverse(f.odom[tau]) * f.odom[i];
  EXPECT_LT((xi[i] - se3_log(gt_rel * se3_inverse(odom_rel))).norm(), 1e-10);
  EXPECT_GT((xi[i] - se3_log(se3_inverse(f.gt[tau - 1]) * f.gt[i] * f.odom[i].inverse() * f.odom[tau - 1])).norm(),
            1e-4);
}

TEST(Algorithm1, KappaOneWithExactErrorsRecoversGroundTruth) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  const auto xi = kappa_window_errors(f.gt, f.odom, 1);
  const Trajectory corrected = apply_correction(f.odom, xi, 1);
  ASSERT_EQ(corrected.size(), f.gt.size());
  EXPECT_LT(max_pose_difference(corrected, f.gt), 1e-9);
  EXPECT_GT(max_pose_difference(f.odom, f.gt), 1.0);  // the bias is not small
}

TEST(Algorithm1, ZeroCorrectionKeepsOdometry) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  const std::vector<Vec6> zero(f.odom.size() - 5, Vec6::Zero());
  EXPECT_LT(max_pose_difference(apply_correction(f.odom, zero, 5), f.odom), 1e-9);
}

// Frames before kappa - 1 are untouched and frame kappa - 1 starts the recursion.
TEST(Algorithm1, EarlyFramesKeepOdometry) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  const int kappa = 10;
  const auto corrected = apply_correction(f.odom, kappa_window_errors(f.gt, f.odom, kappa), kappa);
  for (int k = 0; k < kappa; ++k)
    EXPECT_EQ(corrected[static_cast<std::size_t>(k)], f.odom[static_cast<std::size_t>(k)]);
  EXPECT_NE(corrected[static_cast<std::size_t>(kappa)], f.odom[static_cast<std::size_t>(kappa)]);
}

// With a translation-only bias the even split of Algorithm 1 is nearly exact for every kappa.
TEST(Algorithm1, TranslationBiasIsRemovedForEveryKappa) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  Vec6 b = Vec6::Zero();
  b(2) = 0.01;
  Trajectory odom{f.gt[0]};
  for (std::size_t k = 1; k < f.gt.size(); ++k)
    odom.push_back(odom.back() * f.gt[k - 1].inverse() * f.gt[k] * se3_exp(-b));
  for (int kappa : {2, 5, 10, 20}) {
    const auto corrected = apply_correction(odom, kappa_window_errors(f.gt, odom, kappa), kappa);
    EXPECT_LT(kitti_t_err(f, corrected), 0.02 * kitti_t_err(f, odom)) << "kappa " << kappa;
  }
}

class OracleCorrection : public ::testing::TestWithParam<int> {};

TEST_P(OracleCorrection, ReducesKittiErrorByALargeMargin) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  const int kappa = GetParam();
  const auto corrected = apply_correction(f.odom, kappa_window_errors(f.gt, f.odom, kappa), kappa);
  const double before = kitti_t_err(f, f.odom), after = kitti_t_err(f, corrected);
  EXPECT_GT(before, 1.0);  // several % of drift from the bias
  std::printf("kappa %2d: t_err %.4f %% -> %.4f %%\n", kappa, before, after);
  // Algorithm 1 spreads the window error evenly, which is exact for translation-only bias; a
  // rotation bias couples into translation along the window, so the residual grows with kappa
  // (measured 0.029, 0.12, 0.26, 0.52 % for kappa 2, 5, 10, 20 from 3.0 %).
  EXPECT_LT(after, 0.2 * before) << "kappa " << kappa << ": " << before << " % -> " << after << " %";
}

INSTANTIATE_TEST_SUITE_P(Kappas, OracleCorrection, ::testing::Values(2, 5, 10, 20));

TEST(Algorithm1, SelectDofsKeepsOnlyTheChosenOnes) {
  Vec6 a;
  a << 1, 2, 3, 4, 5, 6;
  const auto out =
      debias::correction::select_dofs({a, 2 * a}, {debias::correction::Dof::kZ, debias::correction::Dof::kPitch});
  Vec6 e;
  e << 0, 0, 3, 0, 5, 0;
  EXPECT_EQ(out[0], e);
  EXPECT_EQ(out[1], 2 * e);
  EXPECT_THROW(debias::correction::select_dofs({a}, {static_cast<debias::correction::Dof>(6)}), debias::InputError);
}

// The paper's setting on a z/pitch bias: correcting z, roll, pitch with oracle errors removes
// most of the drift even though x, y and yaw are left alone.
TEST(Algorithm1, PaperDofsOnAVerticalBias) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  Vec6 b = Vec6::Zero();
  b(2) = 0.01;
  b(4) = 0.0003;
  Trajectory odom{f.gt[0]};
  for (std::size_t k = 1; k < f.gt.size(); ++k)
    odom.push_back(odom.back() * f.gt[k - 1].inverse() * f.gt[k] * se3_exp(-b));
  using debias::correction::Dof;
  const int kappa = 10;
  const auto xi =
      debias::correction::select_dofs(kappa_window_errors(f.gt, odom, kappa), {Dof::kZ, Dof::kRoll, Dof::kPitch});
  const double before = kitti_t_err(f, odom), after = kitti_t_err(f, apply_correction(odom, xi, kappa));
  EXPECT_LT(after, 0.2 * before) << before << " % -> " << after << " %";
}

TEST(Algorithm1, SizeMismatchIsInputError) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const Fixture& f = fixture();
  EXPECT_THROW(apply_correction(f.odom, std::vector<Vec6>(3), 5), debias::InputError);
  EXPECT_THROW(apply_correction(f.odom, {}, 0), debias::InputError);
  EXPECT_THROW(kappa_window_errors(f.gt, Trajectory(f.gt.begin(), f.gt.end() - 1), 1), debias::InputError);
}

}  // namespace

namespace {

// blend_motions: the two ends are the trajectories themselves, and halfway along a constant
// per-step difference (a pure forward translation and a small yaw rate) each step carries half
// of it, so the end point's difference from `a` is half of `b`'s.
TEST(BlendMotions, EndsAreTheTrajectoriesAndHalfwayHalvesAConstantStepDifference) {
  const Fixture& f = fixture();
  Vec6 step_bias;
  step_bias << 0.0, 0.0, 0.002, 0.0, 1e-4, 0.0;  // what a calibration would take out, per step
  Trajectory b{f.odom.front()};
  for (std::size_t k = 1; k < f.odom.size(); ++k)
    b.push_back(b.back() * se3_inverse(f.odom[k - 1]) * f.odom[k] * se3_exp(step_bias));
  EXPECT_LT(max_pose_difference(debias::correction::blend_motions(f.odom, b, 0.0), f.odom),
            1e-7);  // rounding over the drive
  EXPECT_LT(max_pose_difference(debias::correction::blend_motions(f.odom, b, 1.0), b), 1e-6);
  Trajectory half{f.odom.front()};
  for (std::size_t k = 1; k < f.odom.size(); ++k)
    half.push_back(half.back() * se3_inverse(f.odom[k - 1]) * f.odom[k] * se3_exp(0.5 * step_bias));
  EXPECT_LT(max_pose_difference(debias::correction::blend_motions(f.odom, b, 0.5), half), 1e-6);
  EXPECT_THROW((void)debias::correction::blend_motions(f.odom, Trajectory(f.odom.begin(), f.odom.end() - 1), 0.5),
               debias::InputError);
}

}  // namespace
