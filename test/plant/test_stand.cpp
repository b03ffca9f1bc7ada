// HyQ held standing by joint PD plus gravity compensation (issue 2 §5), non-finite input coming
// back as a status, and determinism of the plant.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "plant/plant.h"
#include "plant/scenarios.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using SimTK::Vector;
using test_util::kGravity;

// Default parameters, 3 s of JointHold (PD about the home posture + the static-stance torques)
// from touching the ground with zero clearance. In the last 1.5 s the robot is still: the four
// feet carry the weight (mass summed from the URDF text), each foot a fair share, and the trunk
// neither sinks nor rises by more than 1 mm/s.
TEST(Stand, HyqHeldByPdAndGravityCompensationCarriesItsWeightOnFourFeet) {
  const PlantParams p;
  Plant plant(test_util::Hyq(), p);
  const JointHold hold = StandOnGround(plant);
  const double weight = test_util::UrdfMassSum(test_util::HyqPath()) * kGravity;
  test_util::LineFit z_fit;
  for (int k = 0; k < 3000; ++k) {
    const StepResult r = plant.Step(hold.Torques(plant));
    ASSERT_TRUE(r.ok()) << "t = " << plant.Time() << ": " << r.message;
    if (plant.Time() > 1.5) z_fit.Add(plant.Time(), plant.BasePose().p()[2]);
  }
  double total = 0;
  for (int f = 0; f < plant.NumFeet(); ++f) {
    const ContactSample c = plant.FootContact(f);
    std::printf("[measured] stand foot %d (%s): Fn=%.3f N (%.1f%% of mg/4)\n", f, plant.Model().feet[f].link.c_str(),
                c.normal_force, 100 * c.normal_force / (weight / 4));
    EXPECT_TRUE(c.in_contact) << "foot " << f;
    EXPECT_GT(c.normal_force, 0.2 * weight / 4) << "foot " << f;
    total += c.normal_force;
  }
  const double drift = z_fit.Slope();
  std::printf("[measured] stand: sum Fn=%.4f N, mg=%.4f N (%+.4f%%), trunk height %.5f m, drift %.3e m/s\n", total,
              weight, 100 * (total / weight - 1), plant.BasePose().p()[2], drift);
  ASSERT_EQ(plant.NumFeet(), 4);
  EXPECT_NEAR(total, weight, 0.005 * weight);
  EXPECT_LT(std::abs(drift), 1e-3);
}

// A NaN torque is refused with a status naming the joint, on both stepping paths (gaitlab's own
// Euler and a Simbody integrator), and the state is left as it was.
TEST(StandDivergence, NanTorqueGivesDivergedNamingTheJoint) {
  for (const char* integrator : {"semi_explicit_euler", "rk3"}) {
    PlantParams p;
    p.sim.integrator = integrator;
    Plant plant(test_util::Hyq(), p);
    const JointHold hold = StandOnGround(plant);
    ASSERT_TRUE(plant.Run(hold.Torques(plant), 0.01).ok());
    const int j = plant.JointIndex("rh_kfe_joint");
    Vector tau = hold.Torques(plant);
    tau[j] = std::numeric_limits<double>::quiet_NaN();
    const double t = plant.Time();
    StepResult r;
    EXPECT_NO_THROW(r = plant.Step(tau)) << integrator;
    EXPECT_EQ(r.status, StepStatus::kDiverged) << integrator;
    EXPECT_NE(r.message.find("rh_kfe_joint"), std::string::npos) << integrator << ": " << r.message;
    EXPECT_EQ(plant.Time(), t) << integrator;
  }
}

// A non-finite state (here a NaN joint position set by the caller) is reported as diverged
// after the next step rather than thrown or propagated silently.
TEST(StandDivergence, NanJointPositionGivesANonOkStatus) {
  const PlantParams p;
  Plant plant(test_util::Hyq(), p);
  const JointHold hold = StandOnGround(plant);
  Vector q = plant.JointPositions();
  q[plant.JointIndex("lf_hfe_joint")] = std::numeric_limits<double>::quiet_NaN();
  plant.SetJointPositions(q);
  StepResult r;
  EXPECT_NO_THROW(r = plant.Step(hold.tau_ff));
  std::printf("[measured] NaN joint position: %s: %s\n", StepStatusName(r.status),
              r.message.substr(0, r.message.find('\n')).c_str());
  EXPECT_FALSE(r.ok());
}

// Two plants built from the same model and parameters and driven by the same torques stay
// bit-identical, whether stepped in lockstep or one after the other (no hidden shared state).
TEST(Determinism, SamePlantSameTorquesGiveBitIdenticalStates) {
  const auto model = test_util::Hyq();
  const PlantParams p;
  Plant a(model, p), b(model, p), c(model, p);
  const JointHold hold = StandOnGround(a);
  StandOnGround(b);
  StandOnGround(c);
  // Torques depend only on the tick: a trot-like swing about the hold's feed-forward.
  auto torques = [&](int k) {
    Vector tau = hold.tau_ff;
    for (int j = 0; j < tau.size(); ++j) tau[j] += 20.0 * std::sin(2 * 3.14159265358979 * 2.0 * k * 1e-3 + j);
    return tau;
  };
  auto feedback = [&](const Plant& plant, int k) {  // closed loop too: state -> torque
    Vector tau = hold.Torques(plant);
    const Vector ff = torques(k);
    for (int j = 0; j < tau.size(); ++j) tau[j] += ff[j] - hold.tau_ff[j];
    return tau;
  };
  const int ticks = 500;
  for (int k = 0; k < ticks; ++k) {
    ASSERT_TRUE(a.Step(feedback(a, k)).ok());
    ASSERT_TRUE(b.Step(feedback(b, k)).ok());
  }
  for (int k = 0; k < ticks; ++k) ASSERT_TRUE(c.Step(feedback(c, k)).ok());
  auto same_bits = [](const Vector& x, const Vector& y) {
    if (x.size() != y.size()) return false;
    for (int i = 0; i < x.size(); ++i)
      if (std::memcmp(&x[i], &y[i], sizeof(double)) != 0) return false;
    return true;
  };
  for (const Plant* other : {&b, &c}) {
    EXPECT_TRUE(same_bits(a.State().getQ(), other->State().getQ()));
    EXPECT_TRUE(same_bits(a.State().getU(), other->State().getU()));
    EXPECT_EQ(a.Time(), other->Time());
  }
  // The run did something: the swing moved the joints well away from the held posture.
  double moved = 0;
  for (int j = 0; j < a.NumJoints(); ++j) moved = std::max(moved, std::abs(a.JointPositions()[j] - hold.q_ref[j]));
  EXPECT_GT(moved, 1e-2);
}

}  // namespace
}  // namespace gaitlab
