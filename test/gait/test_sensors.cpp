// What the controller reads (gait/trot_sim.h TrotRunOptions: joint and IMU noise, latency):
// exact by default, the noise a pure function of its seed, and a delay the controller feels.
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

}  // namespace
}  // namespace gaitlab
