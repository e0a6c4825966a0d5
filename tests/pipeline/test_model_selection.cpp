// Nested model selection: the GP is kept where its inputs predict the error, dropped where they
// do not; the low-pass it scores with is an exact moving average.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "debias/correction/correction.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/geometry/se3.hpp"
#include "model_selection.hpp"

using namespace debias;
using namespace debias::pipeline;

namespace {

// Four sequences of one 1-D feature; xi column `dof` is signal(x) + offset + noise.
std::vector<SequenceData> make_sequences(double signal, double offset, double noise, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, noise);
  std::vector<SequenceData> out(4);
  for (std::size_t s = 0; s < out.size(); ++s) {
    const Eigen::Index n = 200;
    Eigen::MatrixXd x(n, 1);
    Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(n, 6);
    double walk = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      walk = std::clamp(walk + 0.1 * u(rng), -1.0, 1.0);  // slowly varying input, as scene features are
      x(i, 0) = walk;
      xi(i, 4) = signal * std::sin(3.0 * walk) + offset + g(rng);
    }
    out[s].name = std::to_string(s);
    out[s].frames = static_cast<std::size_t>(n);
    out[s].inputs["f"] = x;
    out[s].xi = xi;
    out[s].window_length = Eigen::VectorXd::Ones(n);
  }
  return out;
}

// Fits the GP of DOF pitch on feature "f" of every sequence and selects its correction.
Selection fit_and_select(const std::vector<SequenceData>& seqs, int inducing_points, int kappa,
                         const CvStage& cv = CvStage{}) {
  std::vector<const SequenceData*> all;
  for (const auto& s : seqs) all.push_back(&s);
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  stack(all, "f", 4, X, y);
  gp::GpConfig cfg;
  cfg.inducing_points = inducing_points;
  cfg.restarts = 1;
  return select_correction(gp::fit_gp(X, y, cfg), all, "f", 4, kappa, cv);
}

Selection select(const std::vector<SequenceData>& seqs) { return fit_and_select(seqs, 32, 2); }

}  // namespace

TEST(ModelSelection, KeepsTheGpWhereTheFeatureExplainsTheError) {
  const auto s = select(make_sequences(0.01, 0.0, 0.002, 1));
  EXPECT_EQ(s.choice, Correction::kGp);
  EXPECT_LT(s.score_gp, 0.2 * s.score_none);
}

TEST(ModelSelection, DropsTheGpForNoiseButKeepsAConstantBias) {
  const auto s = select(make_sequences(0.0, 0.01, 0.002, 2));
  EXPECT_NE(s.choice, Correction::kNone);           // the bias is worth removing
  EXPECT_LT(s.score_constant, 0.1 * s.score_none);  // and a constant removes it
}

TEST(ModelSelection, PureNoiseIsBestLeftAlone) {
  const auto s = select(make_sequences(0.0, 0.0, 0.002, 3));
  // Nothing here is predictable: no candidate can beat leaving the error alone by much.
  EXPECT_GT(s.score_gp, 0.8 * s.score_none);
  EXPECT_GT(s.score_constant, 0.8 * s.score_none);
}

TEST(ModelSelection, MovingAverageIsCentredAndShrinksAtTheEnds) {
  Eigen::VectorXd v(5);
  v << 1, 2, 3, 4, 10;
  const auto m = moving_average(v, 3);
  EXPECT_DOUBLE_EQ(m(0), 1.5);
  EXPECT_DOUBLE_EQ(m(2), 3.0);
  EXPECT_DOUBLE_EQ(m(4), 7.0);
}

TEST(ModelSelection, ChoicesRoundTripThroughTheirNames) {
  for (auto c : {Correction::kGp, Correction::kConstant, Correction::kNone})
    EXPECT_EQ(correction_from_string(to_string(c)), c);
  EXPECT_THROW(correction_from_string("sometimes"), std::exception);
}

// Drift scoring, with real trajectories: a drive along x at `speed` m a frame whose odometry carries a
// constant pitch error per metre (plus noise), as a miscalibrated lidar's does.
namespace {

SequenceData drive(const std::string& name, double pitch_per_metre, std::uint32_t seed, int kappa = 5,
                   double speed = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 2e-5);
  const int n = 400;
  geometry::Trajectory gt, odom;
  geometry::Mat4 T = geometry::Mat4::Identity(), O = geometry::Mat4::Identity();
  for (int k = 0; k < n; ++k) {
    gt.push_back(T);
    odom.push_back(O);
    geometry::Vec6 step = geometry::Vec6::Zero();
    step(0) = speed;
    step(5) = 0.002;  // a gentle curve, so the segments are not all alike
    const geometry::Mat4 dT = geometry::se3_exp(step);
    geometry::Vec6 err = geometry::Vec6::Zero();
    err(4) = pitch_per_metre * speed + noise(rng);
    T = T * dT;
    O = O * dT * geometry::se3_exp(err);
  }
  SequenceData d;
  d.name = name;
  d.frames = n;
  const auto xi = correction::kappa_window_errors(gt, odom, kappa);
  d.xi.resize(static_cast<Eigen::Index>(xi.size()), 6);
  for (std::size_t i = 0; i < xi.size(); ++i) d.xi.row(static_cast<Eigen::Index>(i)) = xi[i].transpose();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  d.inputs["f"] = Eigen::MatrixXd::NullaryExpr(d.xi.rows(), 1, [&] { return u(rng); });  // uninformative
  d.odometry = odom;
  d.ground_truth = gt;
  d.window_length = window_lengths(odom, kappa);
  return d;
}

Selection select_by_drift(const std::vector<SequenceData>& seqs) { return fit_and_select(seqs, 16, 5); }

}  // namespace

TEST(ModelSelectionByDrift, CorrectsABiasThatEverySequenceShares) {
  const auto s = select_by_drift({drive("a", 1e-4, 1), drive("b", 1.1e-4, 2), drive("c", 0.9e-4, 3),
                                  drive("d", 1.05e-4, 4), drive("e", 0.95e-4, 5)});
  ASSERT_TRUE(s.scored_by_drift);
  EXPECT_NE(s.choice, Correction::kNone) << s.reason;
  EXPECT_GE(s.scale, 0.75) << s.reason;  // a consistent bias is removed, not shrunk away
  EXPECT_GT(s.joint_gain, 0.5);          // and more than halves the inner sequences' drift
  EXPECT_LE(s.joint_worst, 0.0);
}

TEST(ModelSelectionByDrift, LeavesAloneABiasOneSequenceDoesNotShare) {
  // One sequence drifts the other way: correcting by the others' mean would double its drift, and
  // when it is held out the other four agree, so only the spread of the inner changes can tell.
  const auto s = select_by_drift({drive("a", 1e-4, 1), drive("b", 1.1e-4, 2), drive("c", 0.9e-4, 3),
                                  drive("d", 1.05e-4, 4), drive("e", -1e-4, 5)});
  ASSERT_TRUE(s.scored_by_drift);
  EXPECT_EQ(s.choice, Correction::kNone) << s.reason;
  EXPECT_NE(s.reason.find("worse"), std::string::npos);
}

TEST(ModelSelectionByDrift, RefusesWithTooFewTrainingSequences) {
  const auto s = select_by_drift({drive("a", 1e-4, 1), drive("b", 1.1e-4, 2)});
  EXPECT_EQ(s.choice, Correction::kNone);
  EXPECT_NE(s.reason.find("selection_min_sequences"), std::string::npos) << s.reason;
}

namespace {

// constant_level() of column `dof` of `train`, from its targets stacked as the fit sees them.
double level_of(const std::vector<const SequenceData*>& train, int dof, const CvStage& cv) {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  stack_training(train, "f", dof, cv.target_clip, X, y);
  return constant_level(y, train, cv.constant);
}

}  // namespace

// The sensor's bias drifts the odometry per metre: a drive at half the speed gets half the error a
// window. The per-metre constant learned on faster drives predicts a slow one; the per-window
// mean of the others overshoots it.
TEST(ConstantModel, PerMetreFollowsTheHeldOutDrivesSpeed) {
  const std::vector<SequenceData> seqs = {drive("slow", 1e-4, 1, 5, 0.4), drive("a", 1e-4, 2, 5, 1.0),
                                          drive("b", 1e-4, 3, 5, 1.5), drive("c", 1e-4, 4, 5, 2.0)};
  const std::vector<const SequenceData*> others = {&seqs[1], &seqs[2], &seqs[3]};
  const double own = seqs[0].xi.col(4).mean();
  CvStage cv;
  cv.constant = ConstantModel::kPerMetre;
  const double per_metre = constant_prediction(level_of(others, 4, cv), cv.constant, seqs[0]).mean();
  EXPECT_NEAR(level_of(others, 4, cv), 1e-4, 5e-6);
  EXPECT_NEAR(per_metre, own, 0.05 * std::abs(own));
  cv.constant = ConstantModel::kPerWindow;
  const double per_window = constant_prediction(level_of(others, 4, cv), cv.constant, seqs[0]).mean();
  EXPECT_GT(per_window, 3.0 * own);  // the others' windows are 2.5 to 5 times as long
}

TEST(ConstantModel, PerMetreLetsTheSelectionCorrectDrivesOfMixedSpeed) {
  const std::vector<SequenceData> seqs = {drive("a", 1e-4, 1, 5, 0.3), drive("b", 1e-4, 2, 5, 1.0),
                                          drive("c", 1e-4, 3, 5, 2.0), drive("d", 1e-4, 4, 5, 0.6),
                                          drive("e", 1e-4, 5, 5, 1.5)};
  CvStage cv;
  cv.constant = ConstantModel::kPerMetre;
  const auto per_metre = fit_and_select(seqs, 16, 5, cv);
  cv.constant = ConstantModel::kPerWindow;
  const auto per_window = fit_and_select(seqs, 16, 5, cv);
  ASSERT_TRUE(per_metre.scored_by_drift);
  EXPECT_EQ(per_metre.choice, Correction::kConstant) << per_metre.reason;
  EXPECT_GE(per_metre.scale, 0.75) << per_metre.reason;
  EXPECT_GT(per_metre.joint_gain, 0.5) << per_metre.reason;
  EXPECT_GT(per_metre.joint_gain, per_window.joint_gain + 0.1) << per_window.reason;
}

TEST(ConstantModel, WindowLengthsAreTheOdometrysDisplacementOverKappaFrames) {
  geometry::Trajectory odom;
  for (int k = 0; k < 6; ++k) {
    geometry::Vec6 v = geometry::Vec6::Zero();
    v(0) = 0.5 * k * k;  // accelerating along x, turning: the length must not depend on the heading
    v(5) = 0.3 * k;
    odom.push_back(geometry::se3_exp(v));
  }
  const Eigen::VectorXd L = window_lengths(odom, 2);
  ASSERT_EQ(L.size(), 4);
  for (std::size_t i = 0; i < 4; ++i) {
    const geometry::Mat4 relative = odom[i + 2].inverse() * odom[i];
    const double length = relative.topRightCorner<3, 1>().norm();
    EXPECT_NEAR(L(static_cast<Eigen::Index>(i)), length, 1e-9);
  }
  EXPECT_GT(L(3), L(0));
}

namespace {

// Inner predictions of DOF `dof` that are one fixed value on every window of every sequence.
InnerPredictions fixed_predictions(const std::vector<const SequenceData*>& train, int dof, double value) {
  InnerPredictions p;
  p.dof = dof;
  for (const auto* q : train) {
    p.gp.push_back(Eigen::VectorXd::Constant(q->xi.rows(), value));
    p.constant.push_back(p.gp.back());
  }
  return p;
}

// The rows of one correction: `dof` set to `per_window` on every window of `q`.
std::vector<geometry::Vec6> uniform_rows(const SequenceData& q, int dof, double per_window) {
  std::vector<geometry::Vec6> rows(static_cast<std::size_t>(q.xi.rows()), geometry::Vec6::Zero());
  for (auto& r : rows) r(dof) = per_window;
  return rows;
}

}  // namespace

// A second DOF whose correction barely moves the inner sequences' drift must not ride along with
// the DOF that does: here pitch removes most of a shared pitch bias and a z offset of 10 microns
// a window takes another 0.1-0.2 % off every drive's drift, a change the inner CV cannot tell
// from rounding. Taken, it would be applied to a held-out drive it was never tested on (in the
// suite, a roll correction chosen on straight drives and applied to a loop). With
// selection_min_step 0 (a step needs only a better joint gain) it is taken; by default it is not.
TEST(ModelSelectionByDrift, ADofThatBarelyMovesTheInnerDriftIsNotTaken) {
  const int kappa = 5;
  const std::vector<SequenceData> seqs = {drive("a", 1e-4, 1, kappa), drive("b", 1.1e-4, 2, kappa),
                                          drive("c", 0.9e-4, 3, kappa), drive("d", 1.05e-4, 4, kappa)};
  std::vector<const SequenceData*> train;
  for (const auto& s : seqs) train.push_back(&s);
  const std::vector<InnerPredictions> inner = {fixed_predictions(train, 4, 0.8e-4 * kappa),
                                               fixed_predictions(train, 2, -1e-5)};
  const auto chosen = select_corrections(train, inner, kappa, CvStage{});
  ASSERT_EQ(chosen.size(), 2u);
  EXPECT_NE(chosen[0].choice, Correction::kNone) << chosen[0].reason;
  EXPECT_EQ(chosen[1].choice, Correction::kNone) << chosen[1].reason;
  EXPECT_GT(chosen[0].validated_effect, 0.0);  // how far the inner CV saw the correction move a drive
  CvStage any_step;
  any_step.selection_min_step = 0.0;
  EXPECT_NE(select_corrections(train, inner, kappa, any_step)[1].choice, Correction::kNone);
}

// With selection_gated the inner CV scores what will be applied: a GP's rows shrunk by the variance
// gate (here a GP so unsure that its correction all but vanishes), a constant's rows as they are.
// Here the GP predicts each drive's own pitch bias and the constant their mean: ungated the GP
// wins; gated, its rows all but vanish and the constant corrects the bias instead.
TEST(ModelSelectionByDrift, GatedInnerPredictionsScoreTheGpAsItWillBeApplied) {
  const int kappa = 5;
  const std::vector<double> bias = {1e-4, 1.3e-4, 0.7e-4, 1.05e-4};
  std::vector<SequenceData> seqs;
  for (std::size_t j = 0; j < bias.size(); ++j)
    seqs.push_back(
        drive(std::string(1, static_cast<char>('a' + j)), bias[j], static_cast<std::uint32_t>(j + 1), kappa));
  std::vector<const SequenceData*> train;
  for (const auto& s : seqs) train.push_back(&s);
  InnerPredictions pitch = fixed_predictions(train, 4, 1e-4 * kappa);
  for (std::size_t j = 0; j < bias.size(); ++j) pitch.gp[j].setConstant(bias[j] * kappa);
  const auto ungated = select_corrections(train, {pitch}, kappa, CvStage{});
  ASSERT_EQ(ungated[0].choice, Correction::kGp) << ungated[0].reason;
  pitch.gate = 2.0;
  for (const auto* q : train) pitch.gp_var.push_back(Eigen::VectorXd::Constant(q->xi.rows(), 1.0));
  const auto gated = select_corrections(train, {pitch}, kappa, CvStage{});
  EXPECT_EQ(gated[0].choice, Correction::kConstant) << gated[0].reason;
  EXPECT_GT(gated[0].joint_gain, 0.5);
}

// The effect of a correction is its drift measured against the uncorrected odometry: none moves
// nothing, the true errors move the odometry onto the ground truth (so the effect is the drift),
// half of a constant correction moves it half as far.
TEST(CorrectionEffect, IsTheDriftACorrectionRemovesOrAdds) {
  const int kappa = 5;
  const SequenceData d = drive("a", 1e-4, 1, kappa);
  std::vector<geometry::Vec6> oracle;
  for (Eigen::Index i = 0; i < d.xi.rows(); ++i) oracle.push_back(d.xi.row(i).transpose());
  EXPECT_NEAR(correction_effect(d, std::vector<geometry::Vec6>(oracle.size(), geometry::Vec6::Zero()), kappa), 0.0,
              1e-9);
  const double drift =
      eval::evaluate_sequence(d.name, d.ground_truth, d.odometry).metrics.t_err_pct;  // Tr is the identity here
  EXPECT_GT(drift, 0.1);
  EXPECT_NEAR(correction_effect(d, oracle, kappa), drift, 0.1 * drift);
  const double full = correction_effect(d, uniform_rows(d, 4, 1e-4 * kappa), kappa);
  EXPECT_NEAR(correction_effect(d, uniform_rows(d, 4, 0.5e-4 * kappa), kappa), 0.5 * full, 0.05 * full);
}

TEST(CorrectionEffect, ALargerEffectThanValidatedIsScaledBackToIt) {
  EXPECT_DOUBLE_EQ(validated_effect_factor(0.2, 0.1, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(validated_effect_factor(0.2, 0.1, 1.5), 0.75);
  EXPECT_DOUBLE_EQ(validated_effect_factor(0.05, 0.1, 1.0), 1.0);  // within what was tested
  EXPECT_DOUBLE_EQ(validated_effect_factor(0.2, 0.1, 0.0), 1.0);   // the limit off
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(validated_effect_factor(nan, 0.1, 1.0), 1.0);  // no 100 m segment to measure on
  EXPECT_DOUBLE_EQ(validated_effect_factor(0.2, nan, 1.0), 1.0);  // nothing was validated
}
