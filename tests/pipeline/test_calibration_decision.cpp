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

TEST(CalibrationDecision, ARefinementIsTakenOnlyWhereTheBaseHelpsOnAverage) {
  const CalibrationDecision refined =
      decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.6, 0.3, 0.48, 0.24}, CalibrateStage{});
  ASSERT_TRUE(refined.accepted) << refined.reason;
  // The calibration alone made one drive 6 % worse (refused on its own) but helps on average: a
  // constant on top of it may still be taken.
  const CalibrationDecision mixed_base =
      decide_calibration({1.0, 0.5, 0.8, 0.4}, {0.5, 0.25, 0.4, 0.424}, CalibrateStage{});
  ASSERT_FALSE(mixed_base.accepted);
  EXPECT_TRUE(refine_decision(mixed_base, refined, CalibrateStage{}).accepted);
  EXPECT_EQ(refine_decision(mixed_base, refined, CalibrateStage{}).reason, refined.reason);
  // On an almost ideal sensor the calibration alone makes the drives worse: nothing on top of it.
  const CalibrationDecision harmful_base =
      decide_calibration({1.0, 0.5, 0.8, 0.4}, {1.3, 0.6, 0.9, 0.38}, CalibrateStage{});
  ASSERT_LT(harmful_base.mean_gain, 0.0);
  const CalibrationDecision d = refine_decision(harmful_base, refined, CalibrateStage{});
  EXPECT_FALSE(d.accepted);
  EXPECT_NEAR(d.mean_gain, 0.4, 1e-12) << "the evidence is kept, only the verdict changes";
  EXPECT_NE(d.reason.find("does not help them on average"), std::string::npos) << d.reason;
  // A positive mean without a t of min_t is not enough either: gains +4, -3, +1 %.
  const CalibrationDecision weak_base = decide_calibration({1.0, 1.0, 1.0}, {0.96, 1.03, 0.99}, CalibrateStage{});
  ASSERT_GT(weak_base.mean_gain, 0.0);
  EXPECT_FALSE(refine_decision(weak_base, refined, CalibrateStage{}).accepted);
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

TEST(CalibrationConstant, ThePooledRateIsTheMedianDrivesShrunkByTheirDisagreement) {
  auto drive = [](double rate, double length) {
    ErrorSum s;
    s.xi = Vec6::Constant(rate * length);
    s.length = length;
    return s;
  };
  // Three drives agree on 1e-4 per metre, a fourth (its odometry failed) says 5e-4 over a long
  // drive: the length-weighted pool follows the failure, the median does not.
  const std::vector<ErrorSum> drives{drive(1e-4, 100), drive(1.1e-4, 100), drive(0.9e-4, 100), drive(5e-4, 700)};
  EXPECT_NEAR(pooled_error_rate(drives, false)(4), (3e-2 + 3.5e-1) / 1000.0, 1e-12);
  // Median 1.05e-4; the rates' sample variance var{1, 1.1, 0.9, 5} e-8 = 12.02 / 3 e-8, times
  // 1 + 1/4: the shrink factor m^2 / (m^2 + s^2 (1 + 1/n)) = 1.1025 / (1.1025 + 5.008333) = 0.1804.
  EXPECT_NEAR(pooled_error_rate(drives, true)(4), 1.05e-4 * 1.1025 / (1.1025 + 12.02 / 3 * 1.25), 1e-12);
  // Drives that agree exactly are not shrunk; one drive gives no spread, so nothing.
  const std::vector<ErrorSum> same{drive(2e-4, 100), drive(2e-4, 300)};
  EXPECT_NEAR(pooled_error_rate(same, true)(2), 2e-4, 1e-15);
  EXPECT_TRUE(pooled_error_rate({drive(2e-4, 100)}, true).isZero());
}

// A drive on a constant grade: `rise` metres up per metre along x, 1 m a frame.
Trajectory climbing(double rise) {
  Trajectory t;
  for (int k = 0; k < 100; ++k) {
    Mat4 p = Mat4::Identity();
    p(0, 3) = k;
    p(2, 3) = rise * k;
    t.push_back(p);
  }
  return t;
}

TEST(CalibrationConstant, TheConstantIsLearnedOnTheDrivesThatClimbAlike) {
  const double grade = mean_climb(climbing(0.2), 10);
  EXPECT_NEAR(grade, 0.2 / std::sqrt(1.04), 1e-9) << "rise over distance travelled";
  Trajectory standing(50, Mat4::Identity());
  EXPECT_EQ(mean_climb(standing, 10), 0.0) << "a stop climbs nothing";
  // Three hills drives and a flat one: a flat drive has one alike, a 6 % one the hills drives.
  const std::vector<double> climbs{0.05, 0.07, 0.14, 0.006};
  EXPECT_EQ(drives_climbing_alike(climbs, 0.008, 2.0), (std::vector<std::size_t>{3}));
  EXPECT_EQ(drives_climbing_alike(climbs, 0.06, 2.0), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(drives_climbing_alike(climbs, 0.07, 2.0, 1), (std::vector<std::size_t>{0, 2})) << "itself left out";
  EXPECT_TRUE(drives_climbing_alike(climbs, 0.30, 2.0).empty()) << "steeper than twice the steepest";
  EXPECT_EQ(drives_climbing_alike(climbs, 0.30, 0.0).size(), 4u) << "ratio 0: every drive";
}

}  // namespace
