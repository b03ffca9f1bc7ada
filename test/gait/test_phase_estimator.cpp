// Phase estimation: an adaptive oscillator on a synthetic roll signal (fundamental at the stride
// frequency, harmonics, offset, noise; fixed seed) with and without touch-down resetting.
#include "gait/phase_estimator.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "gait/wcpg.h"

#include "../alloc_counter.h"
#include "lib/math.h"

namespace gaitlab {
namespace {

constexpr double kDt = 0.001;  // s


// A trotting robot's roll as seen by the IMU: mean offset, fundamental at the stride frequency
// with a phase lag behind the touch-down, two harmonics and white noise; the reference leg is
// in contact for the first `duty` of each stride.
class SyntheticGait {
 public:
  explicit SyntheticGait(unsigned seed, double f = 1.9) : rng_(seed), f_(f) {}
  void set_frequency(double f) { f_ = f; }
  double frequency() const { return f_; }
  void Advance(double dt) { phase_ = std::fmod(phase_ + 2 * kPi * f_ * dt, 2 * kPi); }
  double phase() const { return phase_; }  // true gait phase, 0 = touch-down
  bool contact() const { return phase_ < 2 * kPi * duty_; }
  double roll() {
    const double a = amplitude_;
    return 0.02 + a * (std::cos(phase_ - 1.0) + 0.3 * std::cos(2 * (phase_ - 0.4)) +
                       0.1 * std::cos(3 * phase_ + 0.5)) +
           noise_ * a * normal_(rng_);
  }
  double amplitude_ = 0.03;  // rad
  double noise_ = 0.1;       // standard deviation, fraction of the amplitude
  double duty_ = 0.4;

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double f_;
  double phase_ = 2.0;  // start mid-stance
};

struct Errors {
  double max_phase = 0;  // rad
  double max_freq = 0;   // relative
};

// Runs until `t_end`, recording the worst errors for t in [t_from, t_end].
Errors Track(PhaseEstimator* est, SyntheticGait* gait, double t_from, double t_end,
             bool touchdowns, double* t) {
  Errors e;
  while (*t < t_end - 1e-9) {
    gait->Advance(kDt);
    *t += kDt;
    est->Update(kDt, gait->roll(), touchdowns && gait->contact());
    if (*t < t_from) continue;
    e.max_phase = std::max(e.max_phase, std::abs(WrapPi(est->phase() - gait->phase())));
    e.max_freq = std::max(e.max_freq, std::abs(est->frequency() / gait->frequency() - 1));
  }
  return e;
}

TEST(PhaseEstimator, LocksWithinThreeStridesFromAGuessThirtyPercentOff) {
  for (double guess : {0.7, 1.0, 1.3})
    for (unsigned seed : {1u, 2u, 3u}) {
      PhaseEstimatorParams p;
      p.f0 = 1.9 * guess;
      PhaseEstimator est(p);
      SyntheticGait gait(seed);
      double t = 0;
      const double three_strides = 3 / gait.frequency();
      Track(&est, &gait, 0, three_strides, true, &t);
      const Errors e = Track(&est, &gait, three_strides, 10.0, true, &t);
      EXPECT_LT(e.max_phase, 0.1) << "guess " << p.f0 << " Hz, seed " << seed;
      EXPECT_LT(e.max_freq, 0.02) << "guess " << p.f0 << " Hz, seed " << seed;
      EXPECT_NEAR(est.oscillator_frequency(), 1.9, 0.02 * 1.9) << "the roll oscillator locked too";
      EXPECT_GE(est.touchdowns(), 17);
    }
}

TEST(PhaseEstimator, TracksTheFrequencyFromTheRollAloneWithoutTouchdowns) {
  for (double guess : {0.7, 1.3}) {
    PhaseEstimatorParams p;
    p.f0 = 1.9 * guess;
    PhaseEstimator est(p);
    SyntheticGait gait(11);
    double t = 0;
    Track(&est, &gait, 0, 3.0, false, &t);
    const Errors e = Track(&est, &gait, 3.0, 12.0, false, &t);
    EXPECT_LT(e.max_freq, 0.02) << "guess " << p.f0 << " Hz";
    EXPECT_EQ(est.touchdowns(), 0);
    // The phase is locked to the roll: its error is the (unknown) roll-to-touch-down offset,
    // constant up to a small wobble.
    double lo = 1e9, hi = -1e9;
    const double ref = WrapPi(est.phase() - gait.phase());
    for (int k = 0; k < 3000; ++k) {
      gait.Advance(kDt);
      est.Update(kDt, gait.roll(), false);
      const double d = WrapPi(est.phase() - gait.phase() - ref);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    EXPECT_LT(hi - lo, 0.2) << "guess " << p.f0 << " Hz";
  }
}

TEST(PhaseEstimator, KeepsThePhaseThroughTheRollWhenTouchdownsStop) {
  PhaseEstimator est;
  SyntheticGait gait(5);
  double t = 0;
  Track(&est, &gait, 0, 5.0, true, &t);
  const Errors e = Track(&est, &gait, 5.0, 10.0, false, &t);
  EXPECT_LT(e.max_phase, 0.1);
  EXPECT_LT(e.max_freq, 0.02);
}

TEST(PhaseEstimator, RelocksAfterAFrequencyChange) {
  PhaseEstimator est;
  SyntheticGait gait(9);
  double t = 0;
  Track(&est, &gait, 0, 5.0, true, &t);
  gait.set_frequency(2.2);
  const double settle = 5.0 + 4 / 2.2;
  Track(&est, &gait, 0, settle, true, &t);
  const Errors e = Track(&est, &gait, settle, 10.0, true, &t);
  EXPECT_LT(e.max_phase, 0.1);
  EXPECT_LT(e.max_freq, 0.02);
}

TEST(PhaseEstimator, WorksAtAnyRollAmplitude) {
  for (double amplitude : {0.005, 0.03, 0.2}) {
    PhaseEstimatorParams p;
    p.f0 = 1.9 * 1.3;
    PhaseEstimator est(p);
    SyntheticGait gait(4);
    gait.amplitude_ = amplitude;
    double t = 0;
    Track(&est, &gait, 0, 3.0, false, &t);
    const Errors e = Track(&est, &gait, 3.0, 8.0, false, &t);
    EXPECT_LT(e.max_freq, 0.02) << amplitude << " rad";
  }
}

TEST(PhaseEstimator, ContactChatterCountsAsOneTouchdown) {
  PhaseEstimator est;
  SyntheticGait gait(3);
  double t = 0;
  int bounces = 0;
  while (t < 5.0) {
    gait.Advance(kDt);
    t += kDt;
    // The foot bounces off the ground three times in the first 15 ms of stance.
    const double since_td = gait.phase() / (2 * kPi * gait.frequency());
    const bool bounce = since_td < 0.015 && static_cast<int>(since_td / 0.0025) % 2 == 1;
    bounces += bounce;
    est.Update(kDt, gait.roll(), gait.contact() && !bounce);
  }
  EXPECT_GT(bounces, 20);
  EXPECT_NEAR(est.touchdowns(), 5.0 * 1.9, 1.0);
  EXPECT_LT(std::abs(WrapPi(est.phase() - gait.phase())), 0.1);
}

TEST(PhaseEstimator, AContactAtTheFirstUpdateIsNotATouchdown) {
  PhaseEstimator est;
  est.Update(kDt, 0.0, true);
  EXPECT_EQ(est.touchdowns(), 0);
  est.Update(kDt, 0.0, false);
  est.Update(kDt, 0.0, true);
  EXPECT_EQ(est.touchdowns(), 1);
  EXPECT_NEAR(est.phase(), 0.0, 1e-12);
}

// Same phase convention as the WCPG: driven by a WCPG's LF stance flag and a roll that follows
// the WCPG's gait, the estimate matches Wcpg::Phase(LF).
TEST(PhaseEstimator, MatchesTheWcpgPhaseConvention) {
  Wcpg wcpg;
  PhaseEstimatorParams p;
  p.f0 = 1.5;
  PhaseEstimator est(p);
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 0.002);
  double worst = 0;
  for (int k = 0; k < 8000; ++k) {
    wcpg.Step(kDt);
    const double phi = wcpg.Phase(0);
    const double roll = 0.015 * std::cos(phi - 2.0) + 0.004 * std::cos(2 * phi) + noise(rng);
    est.Update(kDt, roll, wcpg.foot(0).stance);
    if (wcpg.time() > 3 / 1.9) worst = std::max(worst, std::abs(WrapPi(est.phase() - phi)));
  }
  EXPECT_LT(worst, 0.1);
  EXPECT_NEAR(est.frequency(), wcpg.params().f, 0.01 * wcpg.params().f);
  for (int leg = 0; leg < kNumLegs; ++leg)
    EXPECT_LT(std::abs(WrapPi(est.LegPhase(leg) - wcpg.Phase(leg))), 0.1) << LegName(leg);
}

TEST(PhaseEstimator, LegPhasesFollowTheGaitPattern) {
  PhaseEstimator est;
  SyntheticGait gait(8);
  double t = 0;
  Track(&est, &gait, 0, 2.0, true, &t);
  const double phi = est.phase();
  EXPECT_NEAR(est.LegPhase(0), phi, 1e-12);
  EXPECT_NEAR(std::abs(WrapPi(est.LegPhase(1) - phi)), kPi, 1e-12);
  EXPECT_NEAR(std::abs(WrapPi(est.LegPhase(2) - phi)), kPi, 1e-12);
  EXPECT_NEAR(WrapPi(est.LegPhase(3) - phi), 0.0, 1e-12);
  EXPECT_NEAR(WrapPi(est.LegPhase(3, Gait::kWalk) - phi - 0.5 * kPi), 0.0, 1e-12);
}

TEST(PhaseEstimatorParams, InvalidValuesAreErrorsNamingTheField) {
  struct Case {
    const char* field;
    void (*set)(PhaseEstimatorParams*);
  };
  const Case cases[] = {
      {"f0", [](PhaseEstimatorParams* p) { p->f0 = std::nan(""); }},
      {"f0", [](PhaseEstimatorParams* p) { p->f0 = 10; }},
      {"f_min", [](PhaseEstimatorParams* p) { p->f_min = 0; }},
      {"harmonics", [](PhaseEstimatorParams* p) { p->harmonics = 0; }},
      {"harmonics", [](PhaseEstimatorParams* p) { p->harmonics = 9; }},
      {"phase_gain", [](PhaseEstimatorParams* p) { p->phase_gain = 0; }},
      {"reset_gain", [](PhaseEstimatorParams* p) { p->reset_gain = 1.5; }},
      {"reference_leg", [](PhaseEstimatorParams* p) { p->reference_leg = 4; }},
      {"amplitude_time", [](PhaseEstimatorParams* p) { p->amplitude_time = -1; }},
  };
  for (const Case& c : cases) {
    PhaseEstimatorParams p;
    c.set(&p);
    std::string why;
    EXPECT_FALSE(p.IsValid(&why)) << c.field;
    EXPECT_EQ(why.rfind(std::string(c.field) + " ", 0), 0u) << "'" << why << "' should name " << c.field;
    EXPECT_THROW(PhaseEstimator{p}, Error) << c.field;
  }
  PhaseEstimator est;
  EXPECT_THROW(est.Update(0.0, 0.0, false), Error);
}

TEST(PhaseEstimator, UpdateDoesNotAllocate) {
  PhaseEstimator est;
  SyntheticGait gait(1);
  gait.Advance(kDt);
  const double roll = gait.roll();
  const long before = g_allocations.load();
  for (int k = 0; k < 5000; ++k) est.Update(kDt, roll + 0.01 * std::sin(0.012 * k), (k / 200) % 2);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace gaitlab
