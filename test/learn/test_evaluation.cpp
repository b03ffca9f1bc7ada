// Evaluation of policies on the seed's cost, normalised per speed on the RCF default's run.
#include "learn/evaluation.h"

#include <memory>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace gaitlab
