// The GP's inputs beyond one feature set: joined specs, window means, clipped targets.
#include <gtest/gtest.h>

#include "debias/base/error.hpp"
#include "inputs.hpp"

using namespace debias;
using namespace debias::pipeline;

TEST(Inputs, FeaturePartsSplitsOnPlusAndNamesTheUnknownPart) {
  EXPECT_EQ(feature_parts("normals3"), (std::vector<std::string>{"normals3"}));
  EXPECT_EQ(feature_parts("normals3+velocity6"), (std::vector<std::string>{"normals3", "velocity6"}));
  try {
    feature_parts("normals3+speed");
    FAIL() << "an unknown part must throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'speed'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("velocity6"), std::string::npos) << e.what();
  }
  EXPECT_THROW(feature_parts("normals3+"), InputError);
  EXPECT_THROW(feature_parts(""), InputError);
}

TEST(Inputs, FrameInputsAreRowTauAndWindowInputsTheMeanOfTheLastKappaRows) {
  const int kappa = 3;
  Eigen::MatrixXd per_frame(7, 2);
  for (int r = 0; r < 7; ++r) per_frame.row(r) << r, r * r;
  const Eigen::MatrixXd frame = window_inputs(per_frame, kappa, InputWindow::kFrame, 0);
  ASSERT_EQ(frame.rows(), 4);
  EXPECT_EQ(frame(0, 0), 3);
  EXPECT_EQ(frame(3, 1), 36);
  const Eigen::MatrixXd window = window_inputs(per_frame, kappa, InputWindow::kKappa, 0);
  ASSERT_EQ(window.rows(), 4);
  for (int tau = kappa; tau < 7; ++tau) {
    // rows tau-2, tau-1, tau: the frames whose motion the window error xi(tau) accumulates
    const double mean0 = (3.0 * tau - 3.0) / 3.0;
    const double mean1 = ((tau - 2.0) * (tau - 2.0) + (tau - 1.0) * (tau - 1.0) + tau * tau) / 3.0;
    EXPECT_NEAR(window(tau - kappa, 0), mean0, 1e-12) << tau;
    EXPECT_NEAR(window(tau - kappa, 1), mean1, 1e-12) << tau;
  }
}

TEST(Inputs, ClipTargetsBoundsOutliersAtMedianPlusMinusCMads) {
  Eigen::VectorXd y(9);
  y << -2, -1, 0, 1, 2, 3, 4, 100, -100;  // median 1, |y - 1| median 2 -> MAD 2 * 1.4826
  const Eigen::VectorXd c = clip_targets(y, 3.0);
  const double bound = 3.0 * 1.4826 * 2.0;
  EXPECT_NEAR(c(7), 1.0 + bound, 1e-12);
  EXPECT_NEAR(c(8), 1.0 - bound, 1e-12);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(c(i), y(i));
  EXPECT_EQ(clip_targets(y, 0.0), y);                                                                  // off
  EXPECT_EQ(clip_targets(Eigen::VectorXd::Constant(5, 2.0), 3.0), Eigen::VectorXd::Constant(5, 2.0));  // MAD 0
}

TEST(Inputs, CentredMovingAverageTruncatesAtTheEndsAndKeepsALinearRampInside) {
  Eigen::MatrixXd ramp(9, 1);
  for (int r = 0; r < 9; ++r) ramp(r, 0) = 2.0 * r;
  const Eigen::MatrixXd s = centred_moving_average(ramp, 5);
  ASSERT_EQ(s.rows(), 9);
  for (int r = 2; r < 7; ++r) EXPECT_NEAR(s(r, 0), ramp(r, 0), 1e-12) << r;  // a ramp is its own centred mean
  EXPECT_NEAR(s(0, 0), (0.0 + 2.0 + 4.0) / 3.0, 1e-12);                      // rows 0..2 only
  EXPECT_NEAR(s(8, 0), (12.0 + 14.0 + 16.0) / 3.0, 1e-12);
  EXPECT_EQ(centred_moving_average(ramp, 1), ramp);  // off
  EXPECT_EQ(centred_moving_average(ramp, 0), ramp);
  // The window mean is taken of the smoothed frames.
  Eigen::MatrixXd spike = Eigen::MatrixXd::Zero(9, 1);
  spike(4, 0) = 3.0;
  const Eigen::MatrixXd w = window_inputs(spike, 1, InputWindow::kFrame, 3);
  ASSERT_EQ(w.rows(), 8);
  EXPECT_NEAR(w(2, 0), 1.0, 1e-12);  // frame 3 = mean of frames 2..4
  EXPECT_NEAR(w(4, 0), 1.0, 1e-12);  // frame 5
  EXPECT_NEAR(w(5, 0), 0.0, 1e-12);  // frame 6
}

TEST(Inputs, SlowInputsFollowTheWindowColumnsWithTheirCentredAverageAtFrameTau) {
  const int kappa = 2;
  Eigen::MatrixXd per_frame(11, 2);
  for (int r = 0; r < 11; ++r) per_frame.row(r) << r, (r == 5 ? 10.0 : 0.0);
  const Eigen::MatrixXd w = window_inputs(per_frame, kappa, InputWindow::kKappa, 0, 5);
  ASSERT_EQ(w.rows(), 9);
  ASSERT_EQ(w.cols(), 4);
  // The first columns are exactly what the window alone gives ...
  EXPECT_EQ(w.leftCols(2), window_inputs(per_frame, kappa, InputWindow::kKappa, 0));
  // ... the others the mean of frames tau-2..tau+2 (truncated at the ends).
  for (int tau = kappa; tau < 11; ++tau) {
    const int lo = std::max(0, tau - 2), hi = std::min(10, tau + 2);
    const double ramp = 0.5 * (lo + hi);
    const double spike = (lo <= 5 && 5 <= hi) ? 10.0 / (hi - lo + 1) : 0.0;
    EXPECT_NEAR(w(tau - kappa, 2), ramp, 1e-12) << tau;
    EXPECT_NEAR(w(tau - kappa, 3), spike, 1e-12) << tau;
  }
  EXPECT_EQ(window_inputs(per_frame, kappa, InputWindow::kKappa, 0, 1),
            window_inputs(per_frame, kappa, InputWindow::kKappa, 0));
}
