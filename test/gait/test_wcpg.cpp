// WCPG: the generated foot path against its parameters (shape, timing, phase pattern), the
// output derivatives against finite differences, touch-down adaptation, parameter checking.
#include "gait/wcpg.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lib/config.h"

#include "../alloc_counter.h"
#include "lib/math.h"

namespace gaitlab {
namespace {

constexpr double kDt = 0.001;  // s, control tick

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}


struct Sample {
  double t;
  FootCommand foot[kNumLegs];
  Eigen::Vector2d prim[kNumLegs];
};

// Runs `wcpg` for `duration` seconds and keeps the samples after `keep_after`.
std::vector<Sample> Simulate(Wcpg* wcpg, double duration, double keep_after, double dt = kDt) {
  std::vector<Sample> out;
  const int n = static_cast<int>(std::lround(duration / dt));
  out.reserve(n);
  for (int k = 0; k < n; ++k) {
    wcpg->Step(dt);
    if (wcpg->time() < keep_after) continue;
    Sample s;
    s.t = wcpg->time();
    for (int i = 0; i < kNumLegs; ++i) {
      s.foot[i] = wcpg->foot(i);
      s.prim[i] = wcpg->Primitive(i);
    }
    out.push_back(s);
  }
  return out;
}

// Touch-down (stance begins) and lift-off times of `leg`, refined between ticks by the
// crossing of the primitive's w through 0 (the nominal touch-down level).
void Transitions(const std::vector<Sample>& s, int leg, std::vector<double>* td,
                 std::vector<double>* lo) {
  for (size_t k = 1; k < s.size(); ++k) {
    const bool a = s[k - 1].foot[leg].stance, b = s[k].foot[leg].stance;
    if (a == b) continue;
    const double w0 = s[k - 1].prim[leg].y(), w1 = s[k].prim[leg].y();
    const double t = s[k - 1].t + (s[k].t - s[k - 1].t) * w0 / (w0 - w1);
    (b ? td : lo)->push_back(t);
  }
}

struct Timing {
  double frequency = 0, duty = 0;
};

Timing MeasureTiming(const std::vector<Sample>& s, int leg) {
  std::vector<double> td, lo;
  Transitions(s, leg, &td, &lo);
  Timing out;
  if (td.size() < 3) return out;
  const double period = (td.back() - td.front()) / (td.size() - 1);
  double stance = 0;
  int n = 0;
  for (double a : td)
    for (double b : lo)
      if (b > a) {
        stance += b - a;
        ++n;
        break;
      }
  out.frequency = 1 / period;
  out.duty = stance / n / period;
  return out;
}

// Phase of `leg` relative to LF measured from touch-down times: 2π × (lead of leg's last
// touch-down before LF's last one) / period.
double TouchdownOffset(const std::vector<Sample>& s, int leg) {
  std::vector<double> td0, lo0, tdi, loi;
  Transitions(s, 0, &td0, &lo0);
  Transitions(s, leg, &tdi, &loi);
  const double period = (td0.back() - td0.front()) / (td0.size() - 1);
  const double t0 = td0.back();
  double lead = 1e9;
  for (double t : tdi)
    if (t <= t0 + 1e-9) lead = std::min(lead, t0 - t);
  return std::fmod(2 * kPi * lead / period, 2 * kPi);
}

WcpgParams Consistent(double H, double V, double d, double f) {
  WcpgParams p;
  p.H = H;
  p.V = V;
  p.d = d;
  p.f = f;
  p.L = V * d / f;
  return p;
}

// ------------------------------------------------------------------ shape

TEST(Wcpg, FootPathHasTheCommandedHeightAndLength) {
  for (const WcpgParams& p : {WcpgParams{}, Consistent(0.10, 0.5, 0.45, 1.9), Consistent(0.15, 2.0, 0.35, 2.2)}) {
    Wcpg wcpg(p);
    const auto s = Simulate(&wcpg, 8.0, 4.0);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      double xmin = 1e9, xmax = -1e9, zmax = -1e9, stance_z = 0, mid_stance_z = 0;
      for (const Sample& k : s) {
        const Eigen::Vector3d& q = k.foot[leg].p_OF_H;
        xmin = std::min(xmin, q.x());
        xmax = std::max(xmax, q.x());
        zmax = std::max(zmax, q.z());
        if (k.foot[leg].stance) stance_z = std::max(stance_z, std::abs(q.z()));
        const double stance_frac = k.foot[leg].phase / (2 * kPi * p.d);
        if (stance_frac > 0.1 && stance_frac < 0.9)
          mid_stance_z = std::max(mid_stance_z, std::abs(q.z()));
        EXPECT_EQ(q.y(), 0.0);
      }
      EXPECT_NEAR(zmax, p.H, 0.01 * p.H) << LegName(leg);
      EXPECT_NEAR(xmax - xmin, p.L, 0.01 * p.L) << LegName(leg);
      EXPECT_NEAR(xmax, 0.5 * p.L, 0.01 * p.L) << LegName(leg) << ": touch-down at +L/2";
      // The filter finishes its descent within a few ms of the touch-down instant.
      EXPECT_LT(stance_z, 0.02 * p.H) << LegName(leg);
      EXPECT_LT(mid_stance_z, 0.005 * p.H) << LegName(leg) << ": the stance line is flat";
    }
  }
}

TEST(Wcpg, SwingFollowsTheHalfEllipse) {
  const WcpgParams p;
  Wcpg wcpg(p);
  const auto s = Simulate(&wcpg, 6.0, 4.0);
  int checked = 0;
  for (const Sample& k : s) {
    const FootCommand& f = k.foot[0];
    // Mid-swing, after the k_c pull-in from lift-off has decayed.
    const double swing_frac = (f.phase - 2 * kPi * p.d) / (2 * kPi * (1 - p.d));
    if (swing_frac < 0.3 || swing_frac > 0.9) continue;
    const double u = f.p_OF_H.x() / (0.5 * p.L), w = f.p_OF_H.z() / p.H;
    EXPECT_NEAR(u * u + w * w, 1.0, 2e-3);
    EXPECT_GT(f.v_OF_H.x(), 0) << "swing moves forward";
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Wcpg, StanceLineMovesAtMinusV) {
  for (const WcpgParams& p : {WcpgParams{}, Consistent(0.12, 1.5, 0.4, 2.0)}) {
    Wcpg wcpg(p);
    const auto s = Simulate(&wcpg, 6.0, 4.0);
    int checked = 0;
    for (const Sample& k : s)
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const FootCommand& f = k.foot[leg];
        const double stance_frac = f.phase / (2 * kPi * p.d);
        if (stance_frac < 0.2 || stance_frac > 0.8) continue;
        EXPECT_TRUE(f.stance);
        EXPECT_NEAR(f.v_OF_H.x(), -p.V, 1e-9 * p.V);
        EXPECT_NEAR(f.v_OF_H.z(), 0.0, 1e-9);
        EXPECT_NEAR(f.a_OF_H.norm(), 0.0, 1e-6);
        ++checked;
      }
    EXPECT_GT(checked, 1000);
    EXPECT_DOUBLE_EQ(p.StanceSpeed(), p.V);
  }
}

TEST(Wcpg, StepsInPlaceWithZeroLength) {
  WcpgParams p;
  p.L = 0;
  p.V = 0;
  Wcpg wcpg(p);
  const auto s = Simulate(&wcpg, 5.0, 3.0);
  double zmax = 0;
  for (const Sample& k : s) {
    EXPECT_EQ(k.foot[0].p_OF_H.x(), 0.0);
    zmax = std::max(zmax, k.foot[0].p_OF_H.z());
  }
  EXPECT_NEAR(zmax, p.H, 0.01 * p.H);
}

// L ≠ V·d/f: shape and timing stay as commanded; the stance line runs at L·f/d (tuning note).
TEST(Wcpg, InconsistentLengthKeepsShapeAndTimingAndTracesStanceAtLfOverD) {
  WcpgParams p;
  p.L = 0.30;  // V·d/f would be 0.2
  Wcpg wcpg(p);
  const auto s = Simulate(&wcpg, 8.0, 4.0);
  double xmin = 1e9, xmax = -1e9;
  for (const Sample& k : s) {
    xmin = std::min(xmin, k.foot[0].p_OF_H.x());
    xmax = std::max(xmax, k.foot[0].p_OF_H.x());
    const double stance_frac = k.foot[0].phase / (2 * kPi * p.d);
    if (stance_frac > 0.2 && stance_frac < 0.8) {
      EXPECT_NEAR(k.foot[0].v_OF_H.x(), -p.L * p.f / p.d, 1e-9);
    }
  }
  EXPECT_NEAR(xmax - xmin, p.L, 0.01 * p.L);
  const Timing t = MeasureTiming(s, 0);
  EXPECT_NEAR(t.frequency, p.f, 0.01 * p.f);
  EXPECT_NEAR(t.duty, p.d, 0.02 * p.d);
  EXPECT_NEAR(p.StanceSpeed(), 1.425, 1e-12);
}

TEST(Wcpg, LFromVAppliesTheRcfRule) {
  WcpgParams p;
  p.L_from_V = true;
  p.L = 99;  // ignored
  p.V = 1.2;
  EXPECT_NEAR(p.EffectiveL(), 1.2 * 0.4 / 1.9, 1e-15);
  EXPECT_NEAR(p.StanceSpeed(), 1.2, 1e-12);
  Wcpg wcpg(p);
  const auto s = Simulate(&wcpg, 6.0, 3.0);
  double xmin = 1e9, xmax = -1e9;
  for (const Sample& k : s) {
    xmin = std::min(xmin, k.foot[1].p_OF_H.x());
    xmax = std::max(xmax, k.foot[1].p_OF_H.x());
  }
  EXPECT_NEAR(xmax - xmin, p.EffectiveL(), 0.01 * p.EffectiveL());
}

TEST(Wcpg, RcfTrotScheduleIsConsistent) {
  for (double v : {0.0, 0.25, 0.5, 0.8, 1.0, 1.5, 2.0, 2.5}) {
    const WcpgParams p = RcfTrotParams(v);
    EXPECT_NEAR(p.L, v * p.d / p.f, 1e-15);
    EXPECT_NEAR(p.StanceSpeed(), v, 1e-12);
    EXPECT_GE(p.f, 1.9);
    EXPECT_LE(p.f, 2.2);
  }
  EXPECT_DOUBLE_EQ(RcfTrotParams(1.0).f, 1.9);
  EXPECT_DOUBLE_EQ(RcfTrotParams(1.0).d, 0.40);
  EXPECT_NEAR(RcfTrotParams(0.875).f, 1.90, 1e-12);
  EXPECT_NEAR(RcfTrotParams(1.125).f, 1.95, 1e-12);
}

// ------------------------------------------------------------------ timing

TEST(Wcpg, DutyFactorAndFrequencyAreAsCommanded) {
  struct Case { double d, f, k_coup; };
  for (const Case c : {Case{0.40, 1.9, 0.5}, Case{0.35, 2.2, 0.25}, Case{0.45, 1.7, 2.0},
                       Case{0.50, 1.0, 0.5}, Case{0.70, 1.7, 0.5}, Case{0.40, 3.0, 0.5}}) {
    WcpgParams p = Consistent(0.12, 1.0, c.d, c.f);
    p.k_coup = c.k_coup;
    Wcpg wcpg(p);
    const auto s = Simulate(&wcpg, 10.0, 5.0);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Timing t = MeasureTiming(s, leg);
      EXPECT_NEAR(t.duty, p.d, 0.02 * p.d) << "d " << c.d << " f " << c.f << " " << LegName(leg);
      EXPECT_NEAR(t.frequency, p.f, 0.01 * p.f) << "d " << c.d << " f " << c.f << " " << LegName(leg);
    }
  }
}

TEST(Wcpg, PhaseIsTimeUniformWithTouchdownAtZero) {
  const WcpgParams p;
  Wcpg wcpg(p);
  const auto s = Simulate(&wcpg, 6.0, 4.0);
  for (size_t k = 1; k < s.size(); ++k) {
    // φ(t) − φ(t0) = 2πf (t − t0): per tick, and accumulated (the last few mrad of the coupling
    // transient are still settling after 4 s).
    const double dphi = WrapPi(s[k].foot[2].phase - s[k - 1].foot[2].phase);
    EXPECT_NEAR(dphi, 2 * kPi * p.f * kDt, 0.01 * 2 * kPi * p.f * kDt);
    EXPECT_NEAR(WrapPi(s[k].foot[2].phase - s[0].foot[2].phase - 2 * kPi * p.f * (s[k].t - s[0].t)),
                0.0, 5e-3);
    const double phi = s[k].foot[2].phase;
    EXPECT_GE(phi, 0.0);
    EXPECT_LT(phi, 2 * kPi);
    // Stance ⟺ φ ∈ [0, 2πd), away from the switching instants.
    const double margin = 0.02;
    if (phi > margin && phi < 2 * kPi * p.d - margin) {
      EXPECT_TRUE(s[k].foot[2].stance) << phi;
    }
    if (phi > 2 * kPi * p.d + margin && phi < 2 * kPi - margin) {
      EXPECT_FALSE(s[k].foot[2].stance) << phi;
    }
  }
  EXPECT_NEAR(wcpg.PhaseOfAngle(kPi), 2 * kPi * p.d, 1e-9) << "lift-off at 2πd";
  EXPECT_NEAR(wcpg.PhaseOfAngle(0), 0.0, 1e-12);
  for (double phi : {0.1, 1.0, 2.5, 4.0, 6.0})
    EXPECT_NEAR(wcpg.PhaseOfAngle(wcpg.AngleOfPhase(phi)), phi, 1e-9);
}

// ------------------------------------------------------------------ coupling

TEST(Wcpg, TrotLocksDiagonalsInPhaseAndPairsInAntiphase) {
  for (double d : {0.35, 0.4, 0.5, 0.7}) {
    WcpgParams p = Consistent(0.12, 1.0, d, 1.9);
    Wcpg wcpg(p);
    const auto s = Simulate(&wcpg, 5.0, 3.0);
    // From the measured touch-down times ...
    EXPECT_NEAR(WrapPi(TouchdownOffset(s, 3)), 0.0, 0.05) << "RH with LF, d " << d;
    EXPECT_NEAR(TouchdownOffset(s, 1), kPi, 0.05) << "RF half a stride from LF, d " << d;
    EXPECT_NEAR(TouchdownOffset(s, 2), kPi, 0.05) << "LH half a stride from LF, d " << d;
    // ... and from the WCPG phases.
    const Sample& last = s.back();
    EXPECT_NEAR(WrapPi(last.foot[3].phase - last.foot[0].phase), 0.0, 0.05);
    EXPECT_NEAR(WrapPi(last.foot[2].phase - last.foot[1].phase), 0.0, 0.05);
    EXPECT_NEAR(std::abs(WrapPi(last.foot[1].phase - last.foot[0].phase)), kPi, 0.05);
  }
}

TEST(Wcpg, TrotPatternIsReachedWithinTwoSecondsFromTheStandardStart) {
  Wcpg wcpg;
  const auto s = Simulate(&wcpg, 4.0, 0.0);
  for (const Sample& k : s) {
    if (k.t < 2.0) continue;
    EXPECT_NEAR(std::abs(WrapPi(k.foot[1].phase - k.foot[0].phase)), kPi, 0.05) << k.t;
    EXPECT_NEAR(WrapPi(k.foot[3].phase - k.foot[0].phase), 0.0, 0.05) << k.t;
  }
}

TEST(Wcpg, PaceBoundAndWalkLockToTheirPatterns) {
  for (Gait gait : {Gait::kPace, Gait::kBound, Gait::kWalk}) {
    WcpgParams p = Consistent(0.12, 0.8, gait == Gait::kWalk ? 0.7 : 0.4, 1.9);
    p.gait = GaitName(gait);
    Wcpg wcpg(p);
    const auto s = Simulate(&wcpg, 8.0, 6.0);
    const auto psi = GaitPhaseOffsets(gait);
    for (int leg = 1; leg < kNumLegs; ++leg) {
      EXPECT_NEAR(WrapPi(TouchdownOffset(s, leg) - psi[leg]), 0.0, 0.05) << p.gait << " " << LegName(leg);
      EXPECT_NEAR(WrapPi(s.back().foot[leg].phase - s.back().foot[0].phase - psi[leg]), 0.0, 0.05)
          << p.gait << " " << LegName(leg);
    }
  }
}

TEST(Wcpg, CouplingMatrixIsTheBarasuolTrotMatrix) {
  const CouplingMatrix k = SignedCoupling(Gait::kTrot);
  const CouplingMatrix expected = {{{0, -1, -1, 1}, {-1, 0, 1, -1}, {-1, 1, 0, -1}, {1, -1, -1, 0}}};
  for (int i = 0; i < kNumLegs; ++i)
    for (int j = 0; j < kNumLegs; ++j) EXPECT_DOUBLE_EQ(k[i][j], expected[i][j]) << i << j;
  const CouplingMatrix delta = GaitCoupling(Gait::kWalk);
  EXPECT_NEAR(delta[0][3], 0.5 * kPi, 1e-12);  // RH a quarter stride after LF
  EXPECT_NEAR(delta[0][2], 1.5 * kPi, 1e-12);
}

// ------------------------------------------------------------------ derivatives

TEST(Wcpg, VelocityAndAccelerationAreTheDerivativesOfThePath) {
  WcpgParams p;
  const double dt = 2e-4;
  p.substeps = 4;
  Wcpg wcpg(p);
  Simulate(&wcpg, 3.0, 1e9, dt);  // converge
  const auto s = Simulate(&wcpg, 1.2, 0.0, dt);
  double amax = 0;
  for (const Sample& k : s) amax = std::max(amax, k.foot[0].a_OF_H.norm());
  double worst_v = 0, worst_a = 0;
  for (size_t k = 1; k + 1 < s.size(); ++k)
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Eigen::Vector3d v_fd = (s[k + 1].foot[leg].p_OF_H - s[k - 1].foot[leg].p_OF_H) / (2 * dt);
      const Eigen::Vector3d a_fd = (s[k + 1].foot[leg].v_OF_H - s[k - 1].foot[leg].v_OF_H) / (2 * dt);
      worst_v = std::max(worst_v, (v_fd - s[k].foot[leg].v_OF_H).norm());
      worst_a = std::max(worst_a, (a_fd - s[k].foot[leg].a_OF_H).norm());
    }
  EXPECT_LT(worst_v, 2e-3) << "m/s";
  EXPECT_LT(worst_a, 0.01 * amax) << "m/s^2, peak " << amax;
}

// ------------------------------------------------------------------ sub-steps

// The trot controller's default (gait/trot_policy.cpp) integrates the filter in 2 trapezoidal
// sub-steps per 1 ms tick. Against a converged 1000-sub-step solution of the same network over
// 5 s, the foot targets at HyQ's RCF trot stay within 0.1 mm at 1 m/s and 0.25 mm at 2 m/s
// (measured 0.04 and 0.18 mm; the contact's standing penetration is ~2 mm): the sub-step count
// is not what shapes the gait.
TEST(Wcpg, TwoSubstepsPerTickFollowTheConvergedPath) {
  for (double speed : {1.0, 2.0}) {
    WcpgParams p = RcfTrotParams(speed);
    p.substeps = 1000;
    Wcpg fine(p);
    p.substeps = 2;
    Wcpg coarse(p);
    const auto a = Simulate(&fine, 5.0, 0.0), b = Simulate(&coarse, 5.0, 0.0);
    ASSERT_EQ(a.size(), b.size());
    double worst = 0;
    for (size_t k = 0; k < a.size(); ++k)
      for (int leg = 0; leg < kNumLegs; ++leg)
        worst = std::max(worst, (a[k].foot[leg].p_OF_H - b[k].foot[leg].p_OF_H).norm());
    EXPECT_LT(worst, speed < 1.5 ? 1e-4 : 2.5e-4) << speed << " m/s";
    std::printf("%.1f m/s: 2 sub-steps vs 1000: worst foot-target difference %.2g m\n", speed, worst);
  }
}

// Step starts from the derivatives the outputs were computed with at the current state; a
// parameter change must drop them. Reset's state depends only on the gait, d and b_p, not on the
// step length or the speed, so a pattern reset at one (L, V) and switched to another before its
// first step must step exactly (bit for bit) as one built with the second.
TEST(Wcpg, ChangedParametersTakeEffectAtTheNextStepExactly) {
  const WcpgParams p1 = RcfTrotParams(0.8);
  WcpgParams p2 = p1;
  p2.V *= 1.5;
  p2.L *= 1.5;
  p2.H *= 0.8;
  Wcpg switched(p1);
  switched.Reset();
  switched.SetParams(p2);
  Wcpg built(p2);
  const auto a = Simulate(&switched, 2.0, 0.0), b = Simulate(&built, 2.0, 0.0);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k)
    for (int leg = 0; leg < kNumLegs; ++leg) {
      ASSERT_EQ(a[k].foot[leg].p_OF_H, b[k].foot[leg].p_OF_H) << "tick " << k << " leg " << leg;
      ASSERT_EQ(a[k].foot[leg].v_OF_H, b[k].foot[leg].v_OF_H) << "tick " << k << " leg " << leg;
      ASSERT_EQ(a[k].foot[leg].a_OF_H, b[k].foot[leg].a_OF_H) << "tick " << k << " leg " << leg;
    }
}

// ------------------------------------------------------------------ touch-down adaptation

TEST(Wcpg, EarlyContactStartsTheStanceLineAtOnceWithoutMovingThePhase) {
  WcpgParams p;
  p.adapt_touchdown = true;
  Wcpg wcpg(p);
  WcpgParams nominal_params = p;
  nominal_params.adapt_touchdown = false;
  Wcpg nominal(nominal_params);
  std::array<bool, kNumLegs> contact{};
  for (int k = 0; k < 4000; ++k) {  // converge, contacts at the nominal stance
    for (int i = 0; i < kNumLegs; ++i) contact[i] = nominal.foot(i).stance;
    wcpg.Step(kDt, contact);
    nominal.Step(kDt);
  }
  // Wait until LF is descending at half the step height, then report the contact.
  int guard = 0;
  while (!(wcpg.Primitive(0).x() > 0 && wcpg.Primitive(0).y() < 0.5 && !wcpg.foot(0).stance)) {
    for (int i = 0; i < kNumLegs; ++i) contact[i] = nominal.foot(i).stance;
    wcpg.Step(kDt, contact);
    nominal.Step(kDt);
    ASSERT_LT(++guard, 2000);
  }
  const double z_contact = wcpg.foot(0).p_OF_H.z();
  EXPECT_GT(z_contact, 0.3 * p.H);
  contact[0] = true;
  wcpg.Step(kDt, contact);
  nominal.Step(kDt);
  EXPECT_TRUE(wcpg.foot(0).stance) << "stance from the tick of the contact";
  EXPECT_FALSE(nominal.foot(0).stance);
  bool lifted = false;
  for (int k = 0; k < 600 && !lifted; ++k) {
    contact[0] = wcpg.foot(0).stance;
    for (int i = 1; i < kNumLegs; ++i) contact[i] = nominal.foot(i).stance;
    wcpg.Step(kDt, contact);
    nominal.Step(kDt);
    EXPECT_DOUBLE_EQ(wcpg.Phase(0), nominal.Phase(0)) << "the primitive keeps time";
    if (k == 30) {
      EXPECT_NEAR(wcpg.foot(0).v_OF_H.x(), -p.StanceSpeed(), 1e-3);
      EXPECT_NEAR(wcpg.foot(0).v_OF_H.z(), 0.0, 1e-3);
      EXPECT_NEAR(wcpg.foot(0).p_OF_H.z(), z_contact, 0.1 * p.H) << "foot stays where it landed";
    }
    if (!wcpg.foot(0).stance) {
      lifted = true;
      EXPECT_NEAR(wcpg.Phase(0), 2 * kPi * p.d, 0.05) << "lift-off stays nominal";
    }
  }
  EXPECT_TRUE(lifted);
}

TEST(Wcpg, MissingContactSearchesBelowTheOriginThenForcesStance) {
  WcpgParams p;
  p.adapt_touchdown = true;
  Wcpg wcpg(p);
  const std::array<bool, kNumLegs> none{};
  for (int k = 0; k < 3000; ++k) wcpg.Step(kDt, none);
  double zmin = 0;
  bool stance_seen = false;
  for (int k = 0; k < 2000; ++k) {
    wcpg.Step(kDt, none);
    zmin = std::min(zmin, wcpg.foot(0).p_OF_H.z());
    stance_seen |= wcpg.foot(0).stance;
  }
  EXPECT_NEAR(zmin, -p.td_search_depth * p.H, 0.1 * p.td_search_depth * p.H);
  EXPECT_TRUE(stance_seen);
}

TEST(Wcpg, ContactsAreIgnoredWithoutAdaptation) {
  Wcpg a, b;
  std::array<bool, kNumLegs> all;
  all.fill(true);
  for (int k = 0; k < 2000; ++k) {
    a.Step(kDt, all);
    b.Step(kDt);
  }
  for (int i = 0; i < kNumLegs; ++i) EXPECT_EQ(a.foot(i).p_OF_H, b.foot(i).p_OF_H);
}

// ------------------------------------------------------------------ parameters and hot path

TEST(WcpgParams, InvalidValuesAreErrorsNamingTheField) {
  struct Case {
    const char* field;
    void (*set)(WcpgParams*);
  };
  const Case cases[] = {
      {"H", [](WcpgParams* p) { p->H = std::nan(""); }},
      {"H", [](WcpgParams* p) { p->H = 0; }},
      {"H", [](WcpgParams* p) { p->H = -0.1; }},
      {"d", [](WcpgParams* p) { p->d = 0; }},
      {"d", [](WcpgParams* p) { p->d = 1; }},
      {"d", [](WcpgParams* p) { p->d = 1.5; }},
      {"d", [](WcpgParams* p) { p->d = std::nan(""); }},
      {"f", [](WcpgParams* p) { p->f = 0; }},
      {"f", [](WcpgParams* p) { p->f = -1.9; }},
      {"L", [](WcpgParams* p) { p->L = std::nan(""); }},
      {"V", [](WcpgParams* p) { p->V = INFINITY; }},
      {"substeps", [](WcpgParams* p) { p->substeps = 0; }},
      {"gait", [](WcpgParams* p) { p->gait = "gallop"; }},
      {"alpha", [](WcpgParams* p) { p->alpha = -1; }},
  };
  for (const Case& c : cases) {
    WcpgParams p;
    c.set(&p);
    std::string why;
    EXPECT_FALSE(p.IsValid(&why)) << c.field;
    EXPECT_EQ(why.rfind(std::string(c.field) + " ", 0), 0u) << "'" << why << "' should name " << c.field;
    try {
      Wcpg wcpg(p);
      ADD_FAILURE() << "no error for " << c.field;
    } catch (const Error& e) {
      EXPECT_TRUE(Contains(e.what(), std::string(": ") + c.field + " ")) << e.what();
    }
  }
  Wcpg wcpg;
  WcpgParams bad;
  bad.d = 1.2;
  EXPECT_THROW(wcpg.SetParams(bad), Error);
  EXPECT_DOUBLE_EQ(wcpg.params().d, 0.4) << "a rejected change leaves the parameters";
  EXPECT_THROW(wcpg.Step(0.0), Error);
}

TEST(WcpgParams, JsonRoundTripAndErrorsNameGroupAndField) {
  WcpgParams p;
  p.H = 0.1;
  p.gait = "walk";
  p.substeps = 7;
  WcpgParams q;
  FromJson(ToJson(p), "wcpg", &q);
  EXPECT_EQ(ToJson(q), ToJson(p));
  // Range errors come from IsValid (which names the field, tested above); FromJson adds the
  // group.
  try {
    FromJson(Json{{"d", 1.5}}, "wcpg", &q);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_TRUE(Contains(e.what(), "'wcpg'")) << e.what();
  }
  try {
    FromJson(Json{{"H", "high"}}, "wcpg", &q);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_TRUE(Contains(e.what(), "wcpg.H"));
  }
}

TEST(Wcpg, StepDoesNotAllocate) {
  WcpgParams p;
  p.adapt_touchdown = true;
  Wcpg wcpg(p);
  std::array<bool, kNumLegs> contact{};
  const long before = g_allocations.load();
  for (int k = 0; k < 2000; ++k) {
    contact[k % 4] = (k / 7) % 2;
    wcpg.Step(kDt, contact);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace gaitlab
