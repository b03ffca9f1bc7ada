// Evaluation of policies on the seed's cost, normalised per speed on the RCF default's run.
#include "learn/evaluation.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "learn/speed_list.h"
#include "plant/robot_model.h"
#include "test/expect_error.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {


using test_util::Hyq;

EvaluationOptions Short() {
  EvaluationOptions o;
  o.duration = 3.0;
  o.settle = 1.5;
  return o;
}

TrotPolicy ScaledGains(TrotPolicy p, double k) {
  std::vector<double> g = p.gains.Flatten();
  for (double& x : g) x *= k;
  p.gains.Unflatten(g);
  return p;
}

// The six terms of a candidate (speed, energy, joint limits, torques, pitch/roll, control).
std::vector<double> Terms(const TrotCost& c) {
  return {c.speed, c.energy, c.joint_limits, c.torques, c.pitch_roll, c.control};
}

// The weights are 1 / (the first candidate's term), so what a candidate scores is its raw term
// divided by the reference's.  Hence, with A the RCF default and B = A with 1.2 x the gains:
//  - the reference's own terms are 1 each and it scores their number, 6, whichever policy it
//    is (A in one evaluation, B in the other);
//  - swapping the reference inverts each ratio: (B/A on A) x (A/B on B) = 1 term by term (no
//    term here starts below its floor, TrotCostFloors, which would cap the weight: the runs are
//    without the speed loop, whose speed error would lie below the speed floor);
//  - the control term 1/2 sum (g / g_rcf)^2 of B on A is 1.2^2 times the reference's, and
//    that of A on B 1 / 1.2^2;
//  - a total is the sum of the six terms when it does not fall; a 1%-gain policy falls and
//    pays fall_penalty x the reference's total on top, its control term (0.01)^2.
TEST(Evaluation, TermsAreNormalisedOnTheFirstCandidatesRun) {
  const Legs legs(*Hyq());
  const TrotPolicy a = DefaultTrotPolicy(*Hyq(), legs, 0.8);
  const TrotPolicy b = ScaledGains(a, 1.2);
  TrotParams no_loop;
  no_loop.speed_loop = false;  // the default, said here because the premise above needs it
  const std::vector<EvaluationResult> on_a =
      EvaluatePolicies(Hyq(), PlantParams{}, no_loop, {0.8},
                       {{{"rcf", a}, {"stiff", b}, {"same", a}, {"limp", ScaledGains(a, 0.01)}}}, Short());
  const std::vector<EvaluationResult> on_b =
      EvaluatePolicies(Hyq(), PlantParams{}, no_loop, {0.8}, {{{"rcf", b}, {"rcf default", a}}}, Short());
  ASSERT_EQ(on_a.size(), 4u);
  ASSERT_EQ(on_b.size(), 2u);
  for (const EvaluationResult* r : {&on_a[0], &on_a[1], &on_a[2], &on_b[0], &on_b[1]})
    ASSERT_FALSE(r->summary.fell) << r->label;

  for (const EvaluationResult* ref : {&on_a[0], &on_b[0]}) {
    for (double t : Terms(ref->cost)) EXPECT_NEAR(t, 1.0, 1e-12) << ref->label;
    EXPECT_NEAR(ref->cost.total, 6.0, 1e-12) << ref->label;
  }
  const std::vector<double> b_on_a = Terms(on_a[1].cost), a_on_b = Terms(on_b[1].cost);
  for (size_t i = 0; i < b_on_a.size(); ++i) EXPECT_NEAR(b_on_a[i] * a_on_b[i], 1.0, 1e-9) << "term " << i;
  EXPECT_NEAR(on_a[1].cost.control, 1.2 * 1.2, 1e-12);
  EXPECT_NEAR(on_b[1].cost.control, 1 / (1.2 * 1.2), 1e-12);
  for (const EvaluationResult* r : {&on_a[1], &on_b[1]}) {
    double sum = 0;
    for (double t : Terms(r->cost)) sum += t;
    EXPECT_NEAR(r->cost.total, sum, 1e-12 * sum) << r->label;
  }

  EXPECT_EQ(on_a[2].cost.total, on_a[0].cost.total);  // same policy, same deterministic run
  EXPECT_EQ(on_a[2].label, "same");
  EXPECT_TRUE(on_a[3].summary.fell);
  EXPECT_GT(on_a[3].cost.total, Short().fall_penalty * 6.0);
  EXPECT_NEAR(on_a[3].cost.control, 1e-4, 1e-12);
}

TEST(Evaluation, TheFirstCandidateMustBeTheRcfDefault) {
  const Legs legs(*Hyq());
  const TrotPolicy p = DefaultTrotPolicy(*Hyq(), legs, 1.0);
  test_util::ExpectErrorNaming(
      [&] { EvaluatePolicies(Hyq(), PlantParams{}, TrotParams{}, {1.0}, {{{"learned", p}}}, Short()); },
      {"first candidate", "rcf"});
  test_util::ExpectErrorNaming(
      [&] { EvaluatePolicies(Hyq(), PlantParams{}, TrotParams{}, {1.0, 1.5}, {{{"rcf", p}}}, Short()); },
      {"one candidate list per speed"});
}

TEST(NearestLearnedSpeed, PicksTheClosestLearnedSpeed) {
  const std::vector<double> learned = {0.25, 0.5, 1.0, 2.0};
  EXPECT_EQ(NearestLearnedSpeed(learned, 0.4), 1u);   // 0.1 from 0.5, 0.15 from 0.25
  EXPECT_EQ(NearestLearnedSpeed(learned, 1.4), 2u);   // 0.4 from 1.0, 0.6 from 2.0
  EXPECT_EQ(NearestLearnedSpeed(learned, 1.0), 2u);   // a learned speed is its own nearest
  EXPECT_EQ(NearestLearnedSpeed({1.3}, 0.1), 0u);     // a single learned speed stands in everywhere
}

TEST(NearestLearnedSpeed, ATieGoesToTheLowerSpeed) {
  // 0.75 is exactly halfway between 0.5 and 1.0 (all three are exact binary fractions).
  EXPECT_EQ(NearestLearnedSpeed({0.5, 1.0}, 0.75), 0u);
  EXPECT_EQ(NearestLearnedSpeed({0.25, 0.5, 1.0, 1.5}, 1.25), 2u);
}

TEST(NearestLearnedSpeed, OutsideTheLearnedRangeTakesTheNearestEnd) {
  const std::vector<double> learned = {0.25, 0.5, 1.0, 2.0};
  EXPECT_EQ(NearestLearnedSpeed(learned, 0.0), 0u);
  EXPECT_EQ(NearestLearnedSpeed(learned, 3.0), 3u);
}

TEST(NearestLearnedSpeed, NoLearnedSpeedOrANonFiniteSpeedIsAnError) {
  test_util::ExpectErrorNaming([] { NearestLearnedSpeed({}, 1.0); }, {"no learned speeds"});
  test_util::ExpectErrorNaming([] { NearestLearnedSpeed({0.5, 1.0}, std::nan("")); }, {"not finite"});
}

EvaluateJobOptions ValidJob() {
  EvaluateJobOptions o;
  o.model_path = "model.json";
  o.speeds = {0.9};
  return o;
}

TEST(EvaluateJobOptions, TheDefaultsWithASpeedAreValid) {
  std::string why;
  EXPECT_TRUE(ValidJob().IsValid(&why)) << why;
}

TEST(EvaluateJobOptions, ADurationNotAboveTheSettleTimeNamesDurationAndTheMinimum) {
  EvaluateJobOptions o = ValidJob();
  o.run.duration = 2;  // the settle time is 2 s: nothing would be measured
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"--duration", "2 s"}, true);
  o.run.duration = std::nan("");
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"--duration"}, true);
}

TEST(EvaluateJobOptions, AHugeDurationIsRefusedInsteadOfOverflowingTheStepCount) {
  EvaluateJobOptions o = ValidJob();
  o.run.duration = 1e9;
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"--duration", "3600"}, true);
  o.run.duration = kMaxEvaluationDuration;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

TEST(EvaluateJobOptions, NoSpeedsOrBadThreadsAreNamed) {
  EvaluateJobOptions o = ValidJob();
  o.speeds.clear();
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"--speeds"}, true);
  o = ValidJob();
  o.speeds.assign(kMaxSpeeds + 1, 1.0);
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"--speeds", "1000"}, true);
  o = ValidJob();
  o.run.threads = -1;
  test_util::ExpectErrorNaming([&] { RequireValid(o); }, {"--threads"}, true);
}

TEST(EvaluateJob, InvalidOptionsFailBeforeTheModelIsRead) {
  EvaluateJobOptions o = ValidJob();
  o.model_path = "/nonexistent/gaitlab/model.json";
  o.run.duration = 1;
  test_util::ExpectErrorNaming([&] { RunEvaluateJob(Hyq(), PlantParams{}, TrotParams{}, o); }, {"--duration"}, true);
  o.run.duration = 3;
  test_util::ExpectErrorNaming([&] { RunEvaluateJob(Hyq(), PlantParams{}, TrotParams{}, o); },
                               {"/nonexistent/gaitlab/model.json"}, true);
}

}  // namespace
}  // namespace gaitlab
