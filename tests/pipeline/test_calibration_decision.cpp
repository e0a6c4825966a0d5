// The calibrate stage's test on the training drives' nested runs: applied only where every drive
// stays within the harm budget and the mean gain is clearly positive.
#include <gtest/gtest.h>

#include <cmath>

#include "stage_calibrate.hpp"

using namespace debias::pipeline;

namespace {

TEST(CalibrationDecision, EveryDriveBetterIsAccepted) {
  const CalibrationDecision d = decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.8, 0.45, 0.6, 0.3}, CalibrateStage{});
  EXPECT_TRUE(d.accepted) << d.reason;
  EXPECT_NEAR(d.mean_gain, (0.2 + 0.1 + 0.25 + 0.25) / 4.0, 1e-12);
  EXPECT_NEAR(d.worst, -0.1, 1e-12) << "the least improved drive changed by -10 %";
  EXPECT_NE(d.reason.find("worst -10.0 %"), std::string::npos) << d.reason;
}

TEST(CalibrationDecision, OneDriveMadeWorseBeyondTheBudgetRefusesIt) {
  // Three drives far better, one 6 % worse: the mean is strong, the harm is not allowed.
  const CalibrationDecision d = decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.5, 0.25, 0.4, 0.424}, CalibrateStage{});
  EXPECT_FALSE(d.accepted);
  EXPECT_NEAR(d.worst, 0.06, 1e-12);
  EXPECT_NE(d.reason.find("grew by 6.0 %"), std::string::npos) << d.reason;
  CalibrateStage lenient;  // a budget that both the drive and the predictive bound (+15 %) fit in
  lenient.max_harm = 0.2;
  EXPECT_TRUE(decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.5, 0.25, 0.4, 0.424}, lenient).accepted);
}

TEST(CalibrationDecision, AWeakOrMixedGainIsRefused) {
  // Gains +4 %, -3 %, +1 %: within the budget, but the mean's t is below 1.
  const CalibrationDecision d = decide_calibration({1.0, 1.0, 1.0}, {0.96, 1.03, 0.99}, CalibrateStage{});
  EXPECT_FALSE(d.accepted);
  EXPECT_LT(d.t, 1.0);
  EXPECT_NE(d.reason.find("t "), std::string::npos) << d.reason;
}

TEST(CalibrationDecision, ADriveLikeNoneOfTheTrainingOnesIsNotRiskedOnSpreadEvidence) {
  // Gains +35, +30, +2, -2 %: none beyond the budget and t 1.71, but so spread that a new drive's
  // change is bounded only at +18 % (90 %, Student-t, 3 degrees of freedom).
  const CalibrationDecision d = decide_calibration({1.0, 1.0, 1.0, 1.0}, {0.65, 0.70, 0.98, 1.02}, CalibrateStage{});
  EXPECT_FALSE(d.accepted);
  EXPECT_NEAR(d.t, 1.715, 1e-3);
  EXPECT_NEAR(d.bound, 0.1844, 1e-3);
  EXPECT_NE(d.reason.find("bound a new drive's at +18.4 %"), std::string::npos) << d.reason;
}

TEST(CalibrationDecision, ARefinementIsTakenOnlyOnAnAcceptedBase) {
  // The constant on top gains 40 % on every training drive; the calibration alone made one 6 % worse.
  const CalibrationDecision base = decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.5, 0.25, 0.4, 0.424}, CalibrateStage{});
  const CalibrationDecision refined =
      decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.6, 0.3, 0.48, 0.24}, CalibrateStage{});
  ASSERT_FALSE(base.accepted);
  ASSERT_TRUE(refined.accepted) << refined.reason;
  const CalibrationDecision d = refine_decision(base, refined);
  EXPECT_FALSE(d.accepted);
  EXPECT_NEAR(d.mean_gain, 0.4, 1e-12) << "the evidence is kept, only the verdict changes";
  EXPECT_NE(d.reason.find("the calibration it refines was refused"), std::string::npos) << d.reason;
  const CalibrationDecision good_base =
      decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.9, 0.45, 0.7, 0.35}, CalibrateStage{});
  ASSERT_TRUE(good_base.accepted) << good_base.reason;
  EXPECT_TRUE(refine_decision(good_base, refined).accepted);
  EXPECT_EQ(refine_decision(good_base, refined).reason, refined.reason);
}

TEST(CalibrationDecision, DrivesWithoutADefinedDriftDoNotCount) {
  // A drive too short for a 100 m segment has no t_err: two of three left, fewer than needed.
  const CalibrationDecision d = decide_calibration({NAN, 0.5}, {0.2, 0.4}, CalibrateStage{});
  EXPECT_FALSE(d.accepted);
  EXPECT_NE(d.reason.find("1 training drives"), std::string::npos) << d.reason;
}

}  // namespace

namespace {

using debias::correction::Dof;
using debias::geometry::Mat4;
using debias::geometry::Trajectory;
using debias::geometry::Vec6;

// A straight drive at 1 m a frame, and its odometry pitching 0.1 mrad more each frame and
// climbing 2 mm more: the bias per metre a per-metre constant is for.
void drive_with_bias(Trajectory& truth, Trajectory& odometry) {
  Mat4 gt = Mat4::Identity(), od = Mat4::Identity();
  Vec6 step = Vec6::Zero(), biased = Vec6::Zero();
  step(0) = 1.0;
  biased << 1.0, 0.0, 0.002, 0.0, 1e-4, 0.0;
  for (int k = 0; k < 300; ++k) {
    truth.push_back(gt);
    odometry.push_back(od);
    gt = gt * debias::geometry::se3_exp(step);
    od = od * debias::geometry::se3_exp(biased);
  }
}

TEST(CalibrationConstant, TheErrorPerMetreOfOneDriveRemovesTheSameBiasFromAnother) {
  Trajectory truth, odometry;
  drive_with_bias(truth, odometry);
  const int kappa = 10;
  const ErrorSum sum = error_sum(truth, odometry, kappa);
  EXPECT_NEAR(sum.length, 290.0 * 10.0, 1.0) << "290 windows of 10 m";
  const Vec6 rate = sum.xi / sum.length;
  // xi = ln(M_gt^-1 M_odom) over a window (M its motion): the pitch bias, per metre (z mixes
  // the climb with the pitch's lever arm over the window).
  EXPECT_NEAR(rate(4), 1e-4, 2e-6);
  const Trajectory corrected = with_error_rate(odometry, rate, {Dof::kZ, Dof::kRoll, Dof::kPitch}, kappa);
  const double before = (odometry.back().topRightCorner<3, 1>() - truth.back().topRightCorner<3, 1>()).norm();
  const double after = (corrected.back().topRightCorner<3, 1>() - truth.back().topRightCorner<3, 1>()).norm();
  EXPECT_GT(before, 3.0) << "300 m pitching 0.1 mrad a metre more ends metres off";
  EXPECT_LT(after, 0.05 * before);
  // DOF left out of the list are not touched: a pitch rate alone on roll and yaw does nothing.
  const Trajectory untouched = with_error_rate(odometry, rate, {Dof::kRoll, Dof::kYaw}, kappa);
  EXPECT_LT((untouched.back() - odometry.back()).norm(), 1e-9);
}

}  // namespace
