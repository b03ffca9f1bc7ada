// The clamp counters of a trot run (TrotSummary: IK, torque saturation, joint stops), each
// against a count predicted independently of the counting code, and the run's option checks.
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "gait/phase_estimator.h"
#include "gait/trot_policy.h"
#include "gait/trot_sim.h"
#include "test/expect_error.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using test_util::ExpectErrorNaming;
using test_util::Hyq;

TrotPolicy HyqPolicy(double speed) {
  const Legs legs(*Hyq());
  return DefaultTrotPolicy(*Hyq(), legs, speed);
}

long TicksRun(const TrotSummary& s, const PlantParams& p) { return std::lround(s.sim_time / p.sim.control_period); }

TEST(TrotCounters, NominalTrotReachesEveryFootTargetAndStaysOffTheStops) {
  const PlantParams p;
  TrotRunOptions opt;
  opt.duration = 2.0;
  const TrotSummary s = RunTrot(Hyq(), p, HyqPolicy(0.5), TrotParams{}, opt);
  ASSERT_FALSE(s.fell) << s.message;
  EXPECT_EQ(s.ik_unreachable, 0);
  EXPECT_EQ(s.ik_clamped, 0);
}

// With every effort limit far below any torque the controller commands, the plant clips every
// joint on every tick: saturations = joints x completed ticks (counted by the observer).
TEST(TrotCounters, TinyEffortLimitsSaturateEveryJointEveryTick) {
  auto model = std::make_shared<RobotModel>(*Hyq());
  for (BodySpec& b : model->bodies)
    if (b.type != JointType::kFree && b.type != JointType::kWeld) b.effort = 1e-12;
  const PlantParams p;
  TrotRunOptions opt;
  opt.duration = 0.5;
  long ticks = 0;
  const TrotSummary s =
      RunTrot(model, p, HyqPolicy(0.5), TrotParams{}, opt, [&](const Plant&, const TrotController&) { ++ticks; });
  ASSERT_GT(ticks, 0);
  EXPECT_EQ(s.torque_saturations, 12 * ticks);
  EXPECT_LE(s.max_torque[0], 1e-12);
}

TEST(TrotCounters, NoSaturationCountedWhenEffortLimitsAreOff) {
  PlantParams p;
  p.limits.saturate_effort = false;
  TrotRunOptions opt;
  opt.duration = 0.5;
  const TrotSummary s = RunTrot(Hyq(), p, HyqPolicy(1.0), TrotParams{}, opt);
  EXPECT_EQ(s.torque_saturations, 0);
}

// A 2 m step height puts every swing apex far beyond the legs' reach (HyQ's legs are ~0.7 m):
// unreachable targets are counted, at most one per leg and tick.
TEST(TrotCounters, FootTargetsOutOfReachAreCounted) {
  TrotPolicy policy = HyqPolicy(0.5);
  policy.wcpg.H = 2.0;
  const PlantParams p;
  TrotRunOptions opt;
  opt.duration = 1.0;
  const TrotSummary s = RunTrot(Hyq(), p, policy, TrotParams{}, opt);
  EXPECT_GT(s.ik_unreachable, 0);
  EXPECT_LE(s.ik_unreachable, 4 * TicksRun(s, p));
}

// Joint-stop contacts against a count taken by the observer from the joint angles and the
// model's URDF limits.
TEST(TrotCounters, JointStopContactsMatchAnIndependentCount) {
  TrotPolicy policy = HyqPolicy(1.5);
  policy.wcpg.H = 0.3;  // high steps drive the knees toward their limits
  const PlantParams p;
  TrotRunOptions opt;
  opt.duration = 1.5;
  long expected = 0;
  const TrotSummary s = RunTrot(Hyq(), p, policy, TrotParams{}, opt, [&](const Plant& plant, const TrotController&) {
    const SimTK::Vector q = plant.JointPositions();
    for (int j = 0; j < plant.NumJoints(); ++j) {
      const BodySpec& b = Hyq()->bodies[Hyq()->JointBodies()[j]];
      expected += q[j] < b.lower || q[j] > b.upper;
    }
  });
  EXPECT_EQ(s.joint_stop_contacts, expected);
}

TEST(TrotRunOptions, NonFinitePushIsRejectedNamingTheField) {
  TrotRunOptions opt;
  opt.push_time = 0.1;
  opt.push_force = SimTK::Vec3(NAN, 0, 0);
  opt.push_duration = 0.1;
  ExpectErrorNaming([&] { ValidateRunOptions(opt); }, {"push_force"}, true);
  opt.push_force = SimTK::Vec3(10, 0, 0);
  opt.push_duration = 0;
  ExpectErrorNaming([&] { ValidateRunOptions(opt); }, {"push_duration"}, true);
  opt.push_duration = NAN;
  ExpectErrorNaming([&] { ValidateRunOptions(opt); }, {"push_duration"}, true);
}

TEST(TrotRunOptions, DurationBeyondTheTickRangeIsRejected) {
  TrotRunOptions opt;
  opt.duration = 1e9;  // 1e12 ticks of 1 ms: beyond int
  ExpectErrorNaming([&] { RunTrot(Hyq(), PlantParams{}, HyqPolicy(0.5), TrotParams{}, opt); }, {"duration"}, true);
}

TEST(TrotRun, UnwritableCsvIsAnErrorNamingTheFile) {
  TrotRunOptions opt;
  opt.duration = 0.05;
  opt.csv_path = "/dev/full";
  ExpectErrorNaming([&] { RunTrot(Hyq(), PlantParams{}, HyqPolicy(0.5), TrotParams{}, opt); }, {"/dev/full"}, true);
}

// The settle lasts kTrotSettleTime whatever the control period: at 2 ms it is half the ticks.
TEST(TrotRun, SettleLastsItsTimeAtAnyControlPeriod) {
  for (double period : {1e-3, 2e-3}) {
    PlantParams p;
    p.sim.control_period = period;
    // Fixed steps per tick (the default implicit step splits touch-down ticks in two).
    p.sim.implicit_contact = false;
    p.sim.step = 0.5e-3;
    Plant plant(Hyq(), p);
    TrotController ctrl(Hyq(), HyqPolicy(0.5));
    const long steps0 = plant.NumSteps();
    SettleForTrot(plant, ctrl, TrotRunOptions{});
    const long substeps = std::lround(period / p.sim.step);
    EXPECT_EQ(plant.NumSteps() - steps0, std::lround(kTrotSettleTime / period) * substeps) << period;
  }
}

}  // namespace
}  // namespace gaitlab

namespace gaitlab {
namespace {

// The estimator starts at wcpg.f; a frequency outside its range once failed with an empty reason.
TEST(TrotController, PolicyFrequencyOutsideTheEstimatorRangeIsRejectedNamingIt) {
  TrotPolicy policy = HyqPolicy(0.5);
  policy.wcpg.f = 1e-300;
  ExpectErrorNaming([&] { TrotController c(Hyq(), policy); }, {"wcpg.f"}, true);
}

TEST(PhaseEstimator, InvalidParameterErrorCarriesItsReason) {
  PhaseEstimatorParams p;
  p.f0 = 1e-300;
  ExpectErrorNaming([&] { PhaseEstimator e(p); }, {"f0"}, true);
}

}  // namespace
}  // namespace gaitlab
