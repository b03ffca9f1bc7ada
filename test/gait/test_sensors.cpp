// What the controller reads (gait/trot_sim.h TrotRunOptions: joint and IMU noise, latency):
// exact by default, the noise a pure function of its seed, and a delay the controller feels.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "gait/leg_kinematics.h"
#include "gait/trot_policy.h"
#include "gait/trot_sim.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using test_util::Hyq;

TrotSummary Trot(const TrotRunOptions& o) {
  const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), Legs(*Hyq()), 1.0);
  return RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, o);
}

TrotRunOptions Options() {
  TrotRunOptions o;
  o.duration = 3.0;
  o.settle_time = 1.5;
  return o;
}

// Noise drawn from (noise_seed, tick): the same seed gives the same run, another seed another,
// and either differs from the exact run.
TEST(Sensors, NoiseIsAPureFunctionOfItsSeed) {
  const TrotSummary exact = Trot(Options());
  for (int kind = 0; kind < 2; ++kind) {
    TrotRunOptions o = Options();
    (kind == 0 ? o.joint_noise : o.imu_noise) = 0.005;
    const TrotSummary a = Trot(o), b = Trot(o);
    o.noise_seed = 2;
    const TrotSummary c = Trot(o);
    EXPECT_EQ(a.mean_speed, b.mean_speed) << kind;
    EXPECT_EQ(a.pitch_roll_var, b.pitch_roll_var) << kind;
    EXPECT_NE(a.mean_speed, c.mean_speed) << kind;
    EXPECT_NE(a.pitch_roll_var, exact.pitch_roll_var) << kind;
    EXPECT_FALSE(a.fell) << kind;
  }
}

// A measurement 50 ms old destabilises the stiff joint loops (the suite measures the limit at a
// few ms on HyQ); 1 ms (one tick) does not, but changes the run.
TEST(Sensors, LatencyIsFelt) {
  const TrotSummary exact = Trot(Options());
  TrotRunOptions o = Options();
  o.latency = 0.001;
  const TrotSummary one = Trot(o);
  EXPECT_FALSE(one.fell);
  EXPECT_NE(one.pitch_roll_var, exact.pitch_roll_var);
  o.latency = 0.05;
  EXPECT_TRUE(Trot(o).fell);
  o.latency = -0.01;
  EXPECT_THROW(Trot(o), Error);
}

// With a late measurement the controller knows nothing of a push until the measurement shows it:
// not through its joint loops and not through its inverse dynamics, whose model is set to the
// measured state (not the plant's). A 3 ms latency and a 0.1 s lateral push: the feed-forward
// torques of the ticks computed in the first 3 ms of the push equal the unpushed run's to the
// bit; later ones differ. (Were the inverse dynamics evaluated at the plant's true state, the
// first pushed tick would already differ.) Without latency the push is felt on the next tick.
TEST(Sensors, ALateMeasurementHidesAPushFromTheInverseDynamicsToo) {
  struct Tick {
    double t;
    SimTK::Vector tau_ff;
  };
  auto record = [](const TrotRunOptions& o) {
    std::vector<Tick> ticks;
    const TrotPolicy policy = DefaultTrotPolicy(*Hyq(), Legs(*Hyq()), 1.0);
    RunTrot(Hyq(), PlantParams{}, policy, TrotParams{}, o, [&](const Plant& plant, const TrotController& ctrl) {
      ticks.push_back({plant.Time() - plant.Params().sim.control_period, ctrl.Diagnostics().tau_ff});
    });
    return ticks;
  };
  const double t0 = 1.5, late = 0.003;
  for (const double latency : {late, 0.0}) {
    TrotRunOptions o = Options();
    o.duration = 1.7;
    o.latency = latency;
    TrotRunOptions pushed = o;
    pushed.push_time = t0;
    pushed.push_duration = 0.1;
    pushed.push_force = SimTK::Vec3(0, 2000, 0);
    const std::vector<Tick> a = record(o), b = record(pushed);
    ASSERT_EQ(a.size(), b.size());
    int hidden = 0, felt = 0;
    for (size_t k = 0; k < a.size(); ++k) {
      const double t = a[k].t;
      bool same = true;
      for (int j = 0; j < a[k].tau_ff.size(); ++j) same = same && a[k].tau_ff[j] == b[k].tau_ff[j];
      if (t < t0 - 1e-9) {
        EXPECT_TRUE(same) << "before the push, t = " << t;
      } else if (t < t0 + latency - 1e-9) {
        EXPECT_TRUE(same) << "latency " << latency << ": felt at t = " << t;
        ++hidden;
      } else if (t > t0 + latency + 2e-3 && t < t0 + 0.1) {
        felt += !same;
      }
    }
    EXPECT_EQ(hidden, static_cast<int>(std::lround(latency / 0.001))) << latency;
    EXPECT_GT(felt, 50) << latency;
  }
}

// Contact flags that read wrong: a pure function of the noise seed, drawn after the other noises
// (a joint-noise run keeps its draws when flips are added on top... and the flips change it).
TEST(Sensors, ContactFlipsAreAPureFunctionOfTheirSeed) {
  const TrotSummary exact = Trot(Options());
  TrotRunOptions o = Options();
  o.contact_flip = 0.02;
  const TrotSummary a = Trot(o), b = Trot(o);
  o.noise_seed = 2;
  const TrotSummary c = Trot(o);
  EXPECT_EQ(a.mean_speed, b.mean_speed);
  EXPECT_EQ(a.pitch_roll_var, b.pitch_roll_var);
  EXPECT_NE(a.pitch_roll_var, c.pitch_roll_var);
  EXPECT_NE(a.pitch_roll_var, exact.pitch_roll_var);
  o.contact_flip = 0;
  EXPECT_EQ(Trot(o).pitch_roll_var, exact.pitch_roll_var) << "no flips: the exact run";
  o.contact_flip = 1.5;
  EXPECT_THROW(Trot(o), Error);
}

// WithTrunkPayload: the trunk's mass and inertia scale, nothing else moves.
TEST(Payload, ScalesTheTrunkOnly) {
  const RobotModel& m = *Hyq();
  const RobotModel p = WithTrunkPayload(m, 0.25);
  EXPECT_DOUBLE_EQ(p.bodies[0].mass, 1.25 * m.bodies[0].mass);
  EXPECT_DOUBLE_EQ(p.TotalMass(), m.TotalMass() + 0.25 * m.bodies[0].mass);
  EXPECT_EQ(p.bodies[0].com_B, m.bodies[0].com_B);
  EXPECT_DOUBLE_EQ(p.bodies[0].inertia_com_B(1, 1), 1.25 * m.bodies[0].inertia_com_B(1, 1));
  for (size_t b = 1; b < m.bodies.size(); ++b) EXPECT_EQ(p.bodies[b].mass, m.bodies[b].mass);
  EXPECT_THROW(WithTrunkPayload(m, -1.0), Error);
  EXPECT_THROW(WithTrunkPayload(m, std::nan("")), Error);
}

// The controller's own dynamics model (a nominal plant set to the measured state) gives the
// plant's inverse dynamics: with a payload of 1e-12 the run equals the one without (where the
// controller reads the plant itself) to far below what a control tick moves.
TEST(Payload, TheControllersModelAtTheMeasuredStateIsThePlants) {
  const TrotSummary plain = Trot(Options());
  TrotRunOptions o = Options();
  o.payload = 1e-12;
  const TrotSummary model = Trot(o);
  EXPECT_NEAR(model.mean_speed, plain.mean_speed, 1e-7);
  EXPECT_NEAR(model.cot, plain.cot, 1e-7);
  EXPECT_NEAR(model.pitch_roll_var, plain.pitch_roll_var, 1e-9);
  EXPECT_FALSE(model.fell);
}

// A payload the controller does not know: the robot weighs m g + f m_trunk g (closed form), and
// it trots lower, because its inverse dynamics support the nominal weight only and the joint
// loops give way under the rest (a controller that knew the load would hold the height).
TEST(Payload, IsCarriedAndFeltButNotKnown) {
  const double m_trunk = Hyq()->bodies[0].mass, g = 9.81;
  const TrotSummary plain = Trot(Options());
  TrotRunOptions o = Options();
  o.payload = 0.3;
  const TrotSummary loaded = Trot(o);
  EXPECT_NEAR(loaded.weight - plain.weight, 0.3 * m_trunk * g, 1e-3 * plain.weight);
  EXPECT_FALSE(loaded.fell);
  EXPECT_LT(loaded.standing_height, plain.standing_height) << "more sag under an unknown load";
  o.payload = -1;
  EXPECT_THROW(Trot(o), Error);
}

}  // namespace
}  // namespace gaitlab
