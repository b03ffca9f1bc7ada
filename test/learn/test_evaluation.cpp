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

TEST(Evaluation, TheRcfDefaultScoresSixAndALimpPolicyPaysForItsFall) {
  const Legs legs(*Hyq());
  const TrotPolicy rcf = DefaultTrotPolicy(*Hyq(), legs, 0.8);
  TrotPolicy limp = rcf;
  std::vector<double> g = limp.gains.Flatten();
  for (double& x : g) x *= 0.01;
  limp.gains.Unflatten(g);
  const std::vector<EvaluationResult> r =
      EvaluatePolicies(Hyq(), PlantParams{}, TrotParams{}, {0.8},
                       {{{"rcf", rcf}, {"same", rcf}, {"limp", limp}}}, Short());
  ASSERT_EQ(r.size(), 3u);
  ASSERT_FALSE(r[0].summary.fell);
  // Six objectives of 1 each; the control cost is 1/2 sum (g/g_rcf)^2 normalised to 1 as well.
  EXPECT_NEAR(r[0].cost.total, 6.0, 1e-12);
  for (double t : {r[0].cost.speed, r[0].cost.energy, r[0].cost.joint_limits, r[0].cost.torques,
                   r[0].cost.pitch_roll, r[0].cost.control})
    EXPECT_NEAR(t, 1.0, 1e-12);
  EXPECT_EQ(r[1].cost.total, r[0].cost.total);  // same policy, same deterministic run
  EXPECT_EQ(r[1].label, "same");
  EXPECT_TRUE(r[2].summary.fell);
  EXPECT_GT(r[2].cost.total, 10 * 6.0);  // a fall costs fall_penalty x the RCF total and more
  // Its control cost reflects the 1% gains: (0.01)^2 of the RCF's.
  EXPECT_NEAR(r[2].cost.control, 1e-4, 1e-12);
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
