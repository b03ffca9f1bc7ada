// The derived defaults (gait/robot_defaults.h) against dynamic similarity: HyQ scaled
// geometrically by s (lengths × s, masses × s³, inertias × s⁵) must get every derived setting
// carried by the power of s that its dimension asks for, and HyQ itself, the reference, must get
// its tuned values back.  The expected ratios come from dimensional analysis, not from the code.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "gait/robot_defaults.h"
#include "gait/trot_sim.h"
#include "plant/scenarios.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

// HyQ with every length × s, mass × s³, inertia × s⁵ and torque limit × s⁴ (angles, the home
// pose and the joint limits in rad are unchanged).
std::shared_ptr<const RobotModel> ScaledHyq(double s) {
  RobotModel m = *test_util::Hyq();
  for (BodySpec& b : m.bodies) {
    b.X_PJ.updP() *= s;
    b.com_B *= s;
    b.mass *= s * s * s;
    b.inertia_com_B *= std::pow(s, 5);
    if (std::isfinite(b.effort)) b.effort *= std::pow(s, 4);
  }
  for (FootSpec& f : m.feet) {
    f.p_BS *= s;
    f.radius *= s;
  }
  for (auto& lf : m.link_frames) lf.second.second.updP() *= s;
  return std::make_shared<const RobotModel>(m);
}

struct Derived {
  std::shared_ptr<const RobotModel> model;
  std::unique_ptr<Legs> legs;
  RobotDefaults d;
};
Derived Derive(std::shared_ptr<const RobotModel> model) {
  Derived r;
  r.model = std::move(model);
  r.legs = std::make_unique<Legs>(*r.model);
  r.d = DeriveDefaults(*r.model, *r.legs);
  return r;
}

TEST(RobotDefaults, HyqTheReferenceGetsItsTunedValues) {
  const Derived h = Derive(test_util::Hyq());
  const TrotParams tuned;
  const PlantParams plant;
  EXPECT_EQ(h.d.trot.kp_yaw, tuned.kp_yaw);
  EXPECT_EQ(h.d.trot.kd_yaw, tuned.kd_yaw);
  EXPECT_EQ(h.d.trot.contact_force, tuned.contact_force);
  EXPECT_EQ(h.d.trot.speed_ramp, tuned.speed_ramp);
  EXPECT_EQ(h.d.trot.speed_loop_time, tuned.speed_loop_time);
  EXPECT_EQ(h.d.trot.wrench_length, tuned.wrench_length);
  EXPECT_EQ(h.d.trot.kp_height, tuned.kp_height);
  EXPECT_EQ(h.d.trot.estimator.f_max, tuned.estimator.f_max);
  EXPECT_EQ(h.d.plant.contact.stiffness, plant.contact.stiffness);
  EXPECT_EQ(h.d.plant.contact.dissipation, plant.contact.dissipation);
  EXPECT_EQ(h.d.plant.limits.stop_stiffness, plant.limits.stop_stiffness);
  EXPECT_EQ(h.d.plant.sim.step, plant.sim.step);
  EXPECT_LE(h.d.stability, 0.8);
  // The shipped table's speeds (0.25:2.0:0.25) and evaluation speeds.
  const std::vector<double> table = h.d.TableSpeeds(), eval = h.d.EvaluationSpeeds();
  ASSERT_EQ(table.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(table[i], 0.25 * (i + 1));
  EXPECT_EQ(eval, (std::vector<double>{0.4, 0.9, 1.3, 1.8}));
  // HyQ at 2 m/s is Fr ≈ 0.7 (the figure): h from the URDF, g = 9.81.
  EXPECT_NEAR(h.d.Froude(2.0), 0.7, 0.02);
}

TEST(RobotDefaults, FroudeRoundTripAndHipHeightFromForwardKinematics) {
  const Derived h = Derive(test_util::Hyq());
  for (double fr : {0.02, 0.1, 0.3, 0.7}) EXPECT_NEAR(h.d.Froude(h.d.SpeedAtFroude(fr)), fr, 1e-14);
  // Hip height: HAA origin above the foot centre at the start posture's joint angles (through
  // Fk, not through the start positions' arithmetic), plus the foot radius.
  const auto start = StartFootPositions(*h.legs);
  double hip = 0;
  for (int i = 0; i < kNumLegs; ++i) {
    const LegKinematics& leg = h.legs->leg(i);
    Eigen::Vector3d q;
    ASSERT_TRUE(leg.Ik(start[i], &q).ok());
    hip += (leg.Geometry().p_BHaa.z() - leg.Fk(q).z() + h.model->feet[leg.Foot()].radius) / kNumLegs;
  }
  EXPECT_NEAR(h.d.measures.hip_height, hip, 1e-12);
}

class Similarity : public ::testing::TestWithParam<double> {};

TEST_P(Similarity, ScaledHyqGetsEverySettingByItsDimension) {
  const double s = GetParam();
  const Derived h = Derive(test_util::Hyq());
  const Derived r = Derive(ScaledHyq(s));
  const RobotMeasures &a = h.d.measures, &b = r.d.measures;
  EXPECT_NEAR(b.mass / a.mass, s * s * s, 1e-12);
  EXPECT_NEAR(b.hip_height / a.hip_height, s, 1e-12);
  EXPECT_NEAR(b.half_width / a.half_width, s, 1e-12);
  EXPECT_NEAR(r.d.SpeedAtFroude(0.1) / h.d.SpeedAtFroude(0.1), std::sqrt(s), 1e-12);
  // The policy's factors: length s, frequency 1/√s, joint stiffness m l ∝ s⁴, damping s^4.5,
  // trunk m w² / l ∝ s⁴ (I ω², ω ∝ 1/√l).
  EXPECT_NEAR(r.d.scale.length / h.d.scale.length, s, 1e-12);
  EXPECT_NEAR(r.d.scale.frequency / h.d.scale.frequency, 1 / std::sqrt(s), 1e-12);
  EXPECT_NEAR(r.d.scale.stiffness / h.d.scale.stiffness, std::pow(s, 4), 1e-12);
  EXPECT_NEAR(r.d.scale.damping / h.d.scale.damping, std::pow(s, 4.5), 1e-12);
  EXPECT_NEAR(r.d.scale.trunk / h.d.scale.trunk, std::pow(s, 4), 1e-12);
  // The policy at the same Froude number: the same duty factor, H × s, f × 1/√s, KP × s⁴.
  const double fr = 0.1;
  const TrotPolicy ph = DefaultTrotPolicy(*h.model, *h.legs, h.d.SpeedAtFroude(fr));
  const TrotPolicy pr = DefaultTrotPolicy(*r.model, *r.legs, r.d.SpeedAtFroude(fr));
  EXPECT_NEAR(pr.wcpg.d, ph.wcpg.d, 1e-9);
  EXPECT_NEAR(pr.wcpg.H / ph.wcpg.H, s, 1e-9);
  EXPECT_NEAR(pr.wcpg.f / ph.wcpg.f, 1 / std::sqrt(s), 1e-9);
  EXPECT_NEAR(pr.wcpg.L / ph.wcpg.L, s, 1e-9);  // L = V d / f: √s · √s
  for (int g = 0; g < kNumJointGroups; ++g)
    EXPECT_NEAR(pr.gains.kp[g].Evaluate(1.0) / ph.gains.kp[g].Evaluate(1.0), std::pow(s, 4), 1e-9);
  EXPECT_NEAR(pr.gains.kp_roll / ph.gains.kp_roll, std::pow(s, 4), 1e-9);
  EXPECT_NEAR(pr.gains.kd_roll / ph.gains.kd_roll, std::pow(s, 4.5), 1e-9);  // I ω: KP × √s
  // Rounded controller constants (3 significant figures: 0.5% at most): a force threshold
  // ∝ m g (s³), heading stiffness I_z g / l (s⁴), a time √(l/g) (√s), E* ∝ s (the same Hertz
  // depth relative to h: F / (√R δ^1.5) with F ∝ s³, R ∝ s, δ ∝ s).
  const double tol = 5e-3;
  EXPECT_NEAR(r.d.trot.contact_force / h.d.trot.contact_force / (s * s * s), 1, tol);
  EXPECT_NEAR(r.d.trot.kp_yaw / h.d.trot.kp_yaw / std::pow(s, 4), 1, tol);
  EXPECT_NEAR(r.d.trot.speed_ramp / h.d.trot.speed_ramp / std::sqrt(s), 1, tol);
  EXPECT_NEAR(r.d.trot.speed_loop_time / h.d.trot.speed_loop_time / std::sqrt(s), 1, tol);  // a time
  EXPECT_EQ(r.d.trot.speed_loop_limit, h.d.trot.speed_loop_limit);                        // a force ratio
  EXPECT_NEAR(r.d.trot.wrench_length / h.d.trot.wrench_length / s, 1, tol);  // a length
  EXPECT_NEAR(r.d.trot.estimator.f_max / h.d.trot.estimator.f_max * std::sqrt(s), 1, tol);
  EXPECT_NEAR(r.d.plant.contact.stiffness / h.d.plant.contact.stiffness / s, 1, tol);
  // ... which gives the same static Hertz depth under the standing foot load, relative to h.
  auto depth = [](const Derived& x) {
    const double R = x.model->feet[0].radius;
    return test_util::HertzPenetration(x.d.measures.foot_load, x.d.plant.contact.stiffness, R) / x.d.measures.hip_height;
  };
  EXPECT_NEAR(depth(r) / depth(h), 1, 2 * tol);
  // Table speeds: 8 round steps with the top at most Fr 0.7 and at least 0.7 / (4/3)² (the
  // widest gap of the round series 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8).
  const std::vector<double> v = r.d.TableSpeeds();
  ASSERT_EQ(v.size(), 8u);
  EXPECT_LE(r.d.Froude(v.back()), 0.7 + 1e-9);
  EXPECT_GE(r.d.Froude(v.back()), 0.7 / (16.0 / 9.0) - 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Scales, Similarity, ::testing::Values(0.25, 0.5, 1.6));

TEST(RobotDefaults, AScaledHyqTrotsLikeHyqWhenTimeIsScaledToo) {
  // Dynamic similarity as a closed-loop check: HyQ × 0.3 (2.3 kg) with its URDF joint damping ×
  // s^4.5 as well, the control period and the step × √s, commanded at the same Froude number,
  // must trot like HyQ in dimensionless terms (speed error and roll are dimensionless), up to
  // the rounding of the derived constants to 3 figures.  With the stance force distribution
  // weighing moments against forces in SI units (a fixed 1 m wrench length) it did not: 0.17
  // speed error and 0.15 rad of roll here, against HyQ's 0.13 and 0.04.
  const double s = 0.3;
  RobotModel m = *ScaledHyq(s);
  for (BodySpec& b : m.bodies) b.damping *= std::pow(s, 4.5);
  const Derived h = Derive(test_util::Hyq());
  const Derived r = Derive(std::make_shared<const RobotModel>(m));
  PlantParams pr = r.d.plant;
  pr.sim.control_period = h.d.plant.sim.control_period * std::sqrt(s);
  pr.sim.step = h.d.plant.sim.step * std::sqrt(s);
  TrotRunOptions opt;
  opt.duration = 8;
  opt.settle_time = 2;
  const double fr = 0.3;
  const TrotSummary a = RunTrot(h.model, h.d.plant, DefaultTrotPolicy(*h.model, *h.legs, h.d.SpeedAtFroude(fr)),
                                h.d.trot, opt);
  TrotRunOptions opt_r = opt;
  opt_r.duration *= std::sqrt(s);
  opt_r.settle_time *= std::sqrt(s);
  const TrotSummary b = RunTrot(r.model, pr, DefaultTrotPolicy(*r.model, *r.legs, r.d.SpeedAtFroude(fr)), r.d.trot,
                                opt_r);
  ASSERT_FALSE(a.fell);
  ASSERT_FALSE(b.fell) << b.message;
  std::printf("  [similarity] HyQ: speed error %.4f, max roll %.4f; HyQ x %.1f: %.4f, %.4f\n", a.speed_error,
              a.max_roll, s, b.speed_error, b.max_roll);
  EXPECT_NEAR(b.speed_error, a.speed_error, 0.02);
  EXPECT_LT(b.max_roll, 1.5 * a.max_roll);
  EXPECT_LT(b.max_pitch, 1.5 * a.max_pitch);
}

TEST(RobotDefaults, ASmallRobotGetsAStepItStandsOn) {
  // HyQ at s = 0.2 (0.68 kg, hip 12 cm): the apparent foot mass falls as s³ but the contact's
  // stiffness only as s² (and its knee stops' likewise), so the step must shrink below the
  // default; at the derived step the robot stands (the plant's rest scenario, held pose)
  // without diverging.
  const Derived r = Derive(ScaledHyq(0.2));
  EXPECT_LT(r.d.plant.sim.step, PlantParams().sim.step);
  EXPECT_LE(r.d.stability, 0.8);
  const RestResult rest = RunRest(r.model, r.d.plant, 1.0);
  EXPECT_EQ(rest.status.status, StepStatus::kOk) << rest.status.message;
  EXPECT_LT(rest.base_speed, 0.02 * std::sqrt(9.81 * r.d.measures.hip_height));
  // And it trots at Fr = 0.1 on its derived defaults without a fall (2 s).
  TrotRunOptions opt;
  opt.duration = 2;
  const TrotSummary t = RunTrot(r.model, r.d.plant, DefaultTrotPolicy(*r.model, *r.legs, r.d.SpeedAtFroude(0.1)),
                                r.d.trot, opt);
  EXPECT_FALSE(t.fell);
  EXPECT_EQ(t.status, StepStatus::kOk) << t.message;
}

}  // namespace
}  // namespace gaitlab
