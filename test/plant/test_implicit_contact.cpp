// The linearly implicit contact (sim.implicit_contact, plant.h) at a 1 ms step: stable through
// HyQ's touch-downs where the explicit 1 ms step is not, the trot pattern's stance slip near
// the error-controlled rk3 reference, one dynamics evaluation per tick but for touch-downs.
// (It is the default; the closed-form contact checks of test_contact.cpp also run under the
// explicit 0.5 ms step: ctest's "Explicit05ms." tests.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "plant/bench.h"
#include "plant/plant.h"
#include "plant/robot_model.h"
#include "plant/scenarios.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

PlantParams Implicit1ms() {
  PlantParams p;
  p.sim.implicit_contact = true;
  p.sim.step = 1e-3;
  return p;
}

// HyQ's trot pattern (diagonal pairs lifted 8 cm at 2 Hz under joint PD, touch-downs at ~1 m/s
// foot speed) diverges at an explicit 1 ms step and runs at the implicit one, with one dynamics
// evaluation per tick except in touch-down ticks (two). (ANYmal B's and Solo12's, which need their
// derived plant settings, are checked by Cli.bench.)
TEST(ImplicitContact, OneMillisecondTrotPatternIsStableOnHyqWhereExplicitIsNot) {
  PlantParams explicit_1ms;
  explicit_1ms.sim.implicit_contact = false;
  explicit_1ms.sim.step = 1e-3;
  const BenchFigures e = BenchTrotPattern(test_util::Hyq(), explicit_1ms, 5.0);
  std::printf("[measured] hyq explicit 1 ms: %s %s\n", StepStatusName(e.status.status), e.status.message.c_str());
  EXPECT_FALSE(e.status.ok()) << "the explicit 1 ms step should diverge here";
  const BenchFigures b = BenchTrotPattern(test_util::Hyq(), Implicit1ms(), 5.0);
  std::printf("[measured] hyq implicit 1 ms: %s, evals/tick %.3f, stance slip max %.2f mean %.2f mm\n",
              StepStatusName(b.status.status), b.evals_per_tick, 1e3 * b.max_stance_slip, 1e3 * b.mean_stance_slip);
  EXPECT_TRUE(b.status.ok()) << b.status.message;
  EXPECT_FALSE(b.fell);
  EXPECT_GE(b.evals_per_tick, 1.0);
  EXPECT_LT(b.evals_per_tick, 1.2);
}

// A ball dropped 5 cm on the 1 ms plant bounces as the reference integrator says (rkm at 1e-8):
// the springs are explicit, only the damping implicit, and a step-size change (the touch-down
// sub-steps) kicks by the mean of the two steps (plant.cpp, StepOwn). Restitution within 0.005
// of the reference for c = 0 ... 2 s/m (measured: within 0.0012); undamped, every apex over 3 s
// within 1% of the drop height: no energy created. Backward Euler on the springs as well
// (sim.implicit_stiffness) takes energy out that the physics keeps: restitution 0.03-0.26 low.
TEST(ImplicitContact, DroppedBallReboundsAsTheReferenceIntegratorSays) {
  const double R = 0.05, h0 = 0.05;
  const auto model = test_util::Model(test_util::BallUrdf(1.0, R), "ball");
  for (double c : {0.0, 0.2, 0.5, 1.0, 2.0}) {
    PlantParams p = Implicit1ms();
    p.contact.dissipation = c;
    PlantParams ref = p;
    ref.sim.integrator = "rkm";
    ref.sim.accuracy = 1e-8;
    PlantParams backward = p;
    backward.sim.implicit_stiffness = true;
    const DropResult d = RunDrop(model, p, h0, c == 0 ? 3.0 : 0.3);
    const DropResult r = RunDrop(model, ref, h0, 0.3);
    const DropResult b = RunDrop(model, backward, h0, 0.3);
    ASSERT_TRUE(d.status.ok() && r.status.ok() && b.status.ok()) << "c = " << c;
    std::printf("[measured] drop c=%.1f s/m: restitution 1 ms %.5f, rkm %.5f, springs implicit too %.5f\n", c,
                d.restitution, r.restitution, b.restitution);
    EXPECT_NEAR(d.restitution, r.restitution, 0.005) << "c = " << c;
    EXPECT_LT(b.restitution, r.restitution - 0.02) << "c = " << c;
    if (c == 0) {
      ASSERT_GE(d.apex_heights.size(), 10u);
      for (double apex : d.apex_heights) EXPECT_NEAR(apex, h0, 0.01 * h0);
    }
  }
}

// The 1 ms step's stability bound on the contact springs (gait/robot_defaults.h): with the
// damping implicit and the spring explicit, v+ (1 + a) = v - (b / h) x, x+ = x + h v+ is stable
// iff b < 4 + 2a (a = h c / m, b = h^2 k / m). A ball resting on the ground, its rotation held
// by a huge inertia so that its contact is one tangential oscillator of the ball's mass on the
// anchor spring (k = F_n / stick_length, c = k tangential_time), is nudged sideways at 0.1 mm/s:
// with tangential_time = h / 10 the bound is b < 5; at b = 4.5 the nudge dies out (to 1e-21 of
// it), at b = 5.5 it grows (eigenvalue -1.46 a step) until the friction cone caps it, ~40x the
// nudge; with the springs implicit too (sim.implicit_stiffness) both die out.
double NudgedBallGrowth(double b, bool implicit_stiffness) {
  const double m = 1.0, R = 0.05, h = 1e-3, v0 = 1e-4;
  const std::string urdf =
      "<robot name=\"ball\"><link name=\"ball\"><inertial><origin xyz=\"0 0 0\"/><mass value=\"1\"/>"
      "<inertia ixx=\"1000\" iyy=\"1000\" izz=\"1000\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>"
      "<collision><geometry><sphere radius=\"0.05\"/></geometry></collision></link></robot>";
  PlantParams p = Implicit1ms();
  p.sim.implicit_stiffness = implicit_stiffness;
  p.contact.tangential_time = h / 10;
  const double W = 1 / m + R * R / 1000.0;  // the contact point's apparent inverse mass, tangential
  p.contact.stick_length = h * h * W * m * p.sim.gravity / b;  // k = m g / stick_length
  Plant plant(test_util::Model(urdf, "heavy_ball"), p);
  plant.PlaceOnGround(0.0);
  SettleAtStaticEquilibrium(plant);
  plant.SetBaseVelocity(SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(v0, 0, 0)));
  double late = 0;
  for (int k = 0; k < 300; ++k) {
    if (!plant.Step(SimTK::Vector(0)).ok()) return SimTK::Infinity;
    if (k >= 280) late = std::max(late, std::abs(plant.BaseVelocity()[1][0]));
  }
  return late / v0;
}

TEST(ImplicitContact, ExplicitAnchorSpringIsStableUpToTheDerivedBound) {
  const double stable = NudgedBallGrowth(4.5, false), unstable = NudgedBallGrowth(5.5, false);
  const double backward_stable = NudgedBallGrowth(4.5, true), backward_unstable = NudgedBallGrowth(5.5, true);
  std::printf("[measured] nudged ball, speed at 0.28-0.3 s / nudge: b = 4.5 %.2e, b = 5.5 %.2e; springs implicit "
              "too %.2e / %.2e\n", stable, unstable, backward_stable, backward_unstable);
  EXPECT_LT(stable, 1e-3);
  EXPECT_GT(unstable, 10.0);
  EXPECT_LT(backward_stable, 1e-3);
  EXPECT_LT(backward_unstable, 1e-3);
}

// The stance slip of HyQ's trot pattern against rk3 (error-controlled, accuracy 1e-3) with the
// same contact model and its anchors updated often enough for the sliding to converge
// (kReferenceAnchorUpdates): the mean within 0.5 mm, the largest within 1.5 mm. Over 20 s, where
// the references agree (ANYmal B: rk3 and the 0.1 ms plant within 0.11 mm; over 5 s a touch-down
// bounce more or less moves the mean by ~1 mm): 3.32 against 2.89 mm mean, 4.48 against 4.39
// largest (the springs implicit too: 2.57 mean, an under-slip of the same size); ANYmal B and
// Solo12 in the README (`gaitlab bench --compare rk3`, 20 s: -0.07 and +0.22 mm).
TEST(ImplicitContact, TrotPatternStanceSlipIsNearTheRk3Reference) {
  PlantParams rk3;
  rk3.sim.integrator = "rk3";
  rk3.sim.anchor_updates = kReferenceAnchorUpdates;
  const BenchFigures ref = BenchTrotPattern(test_util::Hyq(), rk3, 20.0);
  const BenchFigures b = BenchTrotPattern(test_util::Hyq(), Implicit1ms(), 20.0);
  ASSERT_TRUE(ref.status.ok() && b.status.ok());
  std::printf("[measured] stance slip max/mean: implicit 1 ms %.2f/%.2f mm, rk3 %.2f/%.2f mm\n", 1e3 * b.max_stance_slip,
              1e3 * b.mean_stance_slip, 1e3 * ref.max_stance_slip, 1e3 * ref.mean_stance_slip);
  EXPECT_NEAR(b.mean_stance_slip, ref.mean_stance_slip, 0.5e-3);
  EXPECT_NEAR(b.max_stance_slip, ref.max_stance_slip, 1.5e-3);
}

// The trot pattern's lift offsets raise each foot by exactly `lift`, straight up, moving only its
// own leg: on HyQ (knees bent at home) and on ANYmal B, whose home pose (the URDF's zeros) has
// straight legs, where a first-order step J+ lift asked, for 8 cm, for 2.0 rad of joint motion and
// would have raised the feet 27 cm.
TEST(ImplicitContact, TrotPatternLiftRaisesEachFootByTheLiftOnBentAndStraightLegs) {
  const auto anymal = std::make_shared<const RobotModel>(
      LoadUrdf(GAITLAB_SOURCE_DIR "/data/robots/anymal_b/anymal_b.urdf"));
  for (const auto& model : {test_util::Hyq(), anymal}) {
    Plant plant(model, Implicit1ms());
    const double lift = 0.06;
    const TrotPattern pat = MakeTrotPattern(plant, 2.0, lift);
    ASSERT_EQ(int(pat.lift_dq.size()), plant.NumFeet());
    for (int f = 0; f < plant.NumFeet(); ++f) {
      plant.SetJointPositions(pat.q_home);
      std::vector<SimTK::Vec3> before;
      for (int g = 0; g < plant.NumFeet(); ++g) before.push_back(plant.FootPosition(g));
      plant.SetJointPositions(pat.q_home + pat.lift_dq[f]);
      for (int g = 0; g < plant.NumFeet(); ++g) {
        const SimTK::Vec3 d = plant.FootPosition(g) - before[g];
        const SimTK::Vec3 want(0, 0, g == f ? lift : 0.0);
        EXPECT_NEAR((d - want).norm(), 0, 1e-5) << model->name << " foot " << f << " moved foot " << g << " by " << d;
      }
    }
  }
}

// The slip spread: its runs' friction scales are 1 + spread (k / (n - 1) - 1/2), both
// coefficients scaled alike; with an odd count the middle run is the unscaled pattern, to the bit
// (the plant is deterministic); mean, sd (n - 1), least and largest are those of the runs.
TEST(ImplicitContact, SlipSpreadRunsTheFrictionScalesAroundTheGivenOnes) {
  const PlantParams p = Implicit1ms();
  const double spread = 1e-3;
  const SlipSpread sp = BenchSlipSpread(test_util::Hyq(), p, 1.5, 3, spread);
  ASSERT_EQ(sp.factors.size(), 3u);
  ASSERT_EQ(sp.runs.size(), 3u);
  EXPECT_DOUBLE_EQ(sp.factors[0], 1 - spread / 2);
  EXPECT_EQ(sp.factors[1], 1.0);
  EXPECT_DOUBLE_EQ(sp.factors[2], 1 + spread / 2);
  const BenchFigures plain = BenchTrotPattern(test_util::Hyq(), p, 1.5);
  ASSERT_TRUE(plain.status.ok());
  EXPECT_GT(plain.stance_phases, 0);
  EXPECT_EQ(sp.runs[1].mean_stance_slip, plain.mean_stance_slip);
  EXPECT_EQ(sp.runs[1].stance_phases, plain.stance_phases);
  double s[3], mean = 0;
  for (int k = 0; k < 3; ++k) mean += (s[k] = sp.runs[k].mean_stance_slip) / 3;
  double ss = 0;
  for (double x : s) ss += (x - mean) * (x - mean);
  EXPECT_NEAR(sp.mean, mean, 1e-15);
  EXPECT_NEAR(sp.sd, std::sqrt(ss / 2), 1e-15);
  EXPECT_EQ(sp.min, std::min({s[0], s[1], s[2]}));
  EXPECT_EQ(sp.max, std::max({s[0], s[1], s[2]}));
  // The scales reach the contact: on slippery ground (mu 0.1, scaled 0.505 / 1 / 1.495 times) the
  // feet slide, every run differently, and on the most slippery the most.
  PlantParams slippery = p;
  slippery.contact.static_friction = slippery.contact.dynamic_friction = 0.1;
  const SlipSpread wide = BenchSlipSpread(test_util::Hyq(), slippery, 1.5, 3, 0.99);
  std::printf("[measured] mean stance slip at mu 0.0505 / 0.1 / 0.1495: %.2f / %.2f / %.2f mm\n",
              1e3 * wide.runs[0].mean_stance_slip, 1e3 * wide.runs[1].mean_stance_slip,
              1e3 * wide.runs[2].mean_stance_slip);
  EXPECT_NE(wide.runs[0].mean_stance_slip, wide.runs[1].mean_stance_slip);
  EXPECT_NE(wide.runs[2].mean_stance_slip, wide.runs[1].mean_stance_slip);
  EXPECT_GT(wide.runs[0].mean_stance_slip, wide.runs[1].mean_stance_slip);
  EXPECT_GT(wide.runs[0].mean_stance_slip, wide.runs[2].mean_stance_slip);
  EXPECT_GT(wide.runs[1].mean_stance_slip, 2 * plain.mean_stance_slip);
  EXPECT_THROW(BenchSlipSpread(test_util::Hyq(), p, 1.5, 0), std::exception);
}

}  // namespace
}  // namespace gaitlab
