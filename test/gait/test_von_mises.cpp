// Phase-scheduled gains on Von Mises bases: partition of unity, peak placement, the width rule,
// the RCF swing/stance initialisation, the GainPolicy's flat vector and JSON forms.
#include "gait/von_mises.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lib/config.h"

#include "../alloc_counter.h"

namespace gaitlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(PhaseScheduledGain, ConstantWeightsGiveAConstantGain) {
  for (int n : {3, 8, 10, 16})
    for (double iota : {0.05, 0.3, 0.5, 0.9}) {
      const double value = 250.0;
      const PhaseScheduledGain g(n, iota, value);
      double ripple = 0;
      for (int k = -2000; k <= 12000; ++k) {
        const double phase = 2 * kPi * k / 10000.0;  // also outside [0, 2π)
        ripple = std::max(ripple, std::abs(g(phase) - value) / value);
      }
      EXPECT_LT(ripple, 1e-12) << "N " << n << " iota " << iota;
    }
}

TEST(PhaseScheduledGain, AGainWithOneLargeWeightPeaksAtThatCentre) {
  for (int n : {8, 10})
    for (int hot = 0; hot < n; ++hot) {
      std::vector<double> w(n, 100.0);
      w[hot] = 1000.0;
      const PhaseScheduledGain g(w, 0.3);
      double best = -1, best_phase = 0;
      const int samples = 36000;
      for (int k = 0; k < samples; ++k) {
        const double phase = 2 * kPi * k / samples;
        if (g(phase) > best) {
          best = g(phase);
          best_phase = phase;
        }
      }
      const double miss = std::abs(std::remainder(best_phase - g.centre(hot), 2 * kPi));
      EXPECT_LT(miss, 2 * kPi / samples * 1.01) << "N " << n << " basis " << hot;
      // Symmetric about the centre.
      for (double off : {0.1, 0.4, 1.0})
        EXPECT_NEAR(g(g.centre(hot) + off), g(g.centre(hot) - off), 1e-9);
      EXPECT_LE(best, 1000.0);
    }
}

TEST(PhaseScheduledGain, NormalisedActivationsArePositiveAndSumToOne) {
  const PhaseScheduledGain g(std::vector<double>{5, 1, 7, 3, 9, 2, 8, 4}, 0.3);
  double act[8];
  for (int k = 0; k < 1000; ++k) {
    const double phase = -3.0 + 0.0123 * k;
    g.Activations(phase, act);
    double sum = 0, dot = 0;
    for (int i = 0; i < 8; ++i) {
      EXPECT_GT(act[i], 0.0);
      EXPECT_LE(act[i], 1.0);
      sum += act[i];
      dot += act[i] * g.weights()[i];
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);
    EXPECT_NEAR(dot, g(phase), 1e-12);
    EXPECT_GE(g(phase), 1.0);
    EXPECT_LE(g(phase), 9.0) << "a convex combination of the weights";
  }
}

TEST(PhaseScheduledGain, WidthMakesNeighboursIntersectAtTheRequestedHeight) {
  for (int n : {8, 10})
    for (double iota : {0.3, 0.5}) {
      const double h = VonMisesWidth(n, iota);
      EXPECT_DOUBLE_EQ(h, std::log(iota) / (std::cos(kPi / n) - 1));
      const double mid = 0.5 * 2 * kPi / n;  // half-way between c_0 and c_1
      EXPECT_NEAR(std::exp(h * (std::cos(mid) - 1)), iota, 1e-12);
      EXPECT_NEAR(std::exp(h * (std::cos(mid - 2 * kPi / n) - 1)), iota, 1e-12);
      EXPECT_DOUBLE_EQ(PhaseScheduledGain(n, iota, 1.0).width(), h);
    }
  EXPECT_NEAR(VonMisesWidth(8, 0.3), 15.82, 0.01);
  EXPECT_THROW(VonMisesWidth(1, 0.3), Error);
  EXPECT_THROW(VonMisesWidth(8, 0.0), Error);
  EXPECT_THROW(VonMisesWidth(8, 1.0), Error);
}

TEST(PhaseScheduledGain, SwingStanceInitialisationReproducesBothValues) {
  struct Pair { double swing, stance; };
  // RCF Kp and Kd (notes §2.7) plus a reversed pair.
  const Pair pairs[] = {{300, 200}, {300, 100}, {12, 10}, {8, 8}, {6, 6}, {100, 300}};
  for (int n : {8, 10})
    for (double d : {0.35, 0.4, 0.45, 0.5, 0.6, 0.7})
      for (const Pair& pr : pairs) {
        const auto g = PhaseScheduledGain::SwingStance(pr.swing, pr.stance, d, n);
        const std::string what = "N " + std::to_string(n) + " d " + std::to_string(d);
        EXPECT_NEAR(g(kPi * d), pr.stance, 0.01 * pr.stance) << what << " mid-stance";
        EXPECT_NEAR(g(kPi * (1 + d)), pr.swing, 0.01 * pr.swing) << what << " mid-swing";
        EXPECT_NEAR(g(0.0), 0.5 * (pr.swing + pr.stance), 1e-9) << what << " switch centred on touch-down";
        if (pr.swing == pr.stance) continue;
        // The lift-off switch (gain at the mean value) is within half a basis spacing of 2πd.
        const double mean = 0.5 * (pr.swing + pr.stance);
        double a = kPi * d, b = kPi * (1 + d);
        for (int it = 0; it < 60; ++it) {
          const double c = 0.5 * (a + b);
          ((g(c) - mean) * (g(a) - mean) > 0 ? a : b) = c;
        }
        EXPECT_NEAR(a, 2 * kPi * d, kPi / n + 1e-9) << what;
      }
}

TEST(PhaseScheduledGain, WeightsKeepTheirCount) {
  PhaseScheduledGain g(8, 0.3, 1.0);
  EXPECT_THROW(g.set_weights(std::vector<double>(7, 1.0)), Error);
  g.set_weights(std::vector<double>(8, 2.0));
  EXPECT_DOUBLE_EQ(g(1.0), 2.0);
}

// ------------------------------------------------------------------ GainPolicy

TEST(GainPolicy, DefaultsAreTheRcfSwingAndStanceGains) {
  const GainPolicy p;  // RCF, duty 0.4
  const double d = 0.4;
  JointGains stance, swing;
  p.Evaluate(kPi * d, &stance);
  p.Evaluate(kPi * (1 + d), &swing);
  const double kp_st[] = {200, 100, 100}, kd_st[] = {10, 8, 6};
  const double kp_sw[] = {300, 300, 300}, kd_sw[] = {12, 8, 6};
  for (int g = 0; g < kNumJointGroups; ++g) {
    EXPECT_NEAR(stance.kp[g], kp_st[g], 0.01 * kp_st[g]) << JointGroupName(g);
    EXPECT_NEAR(stance.kd[g], kd_st[g], 0.01 * kd_st[g]) << JointGroupName(g);
    EXPECT_NEAR(swing.kp[g], kp_sw[g], 0.01 * kp_sw[g]) << JointGroupName(g);
    EXPECT_NEAR(swing.kd[g], kd_sw[g], 0.01 * kd_sw[g]) << JointGroupName(g);
  }
  EXPECT_EQ(p.kp_roll, 2000.0);
  EXPECT_EQ(p.kd_roll, 200.0);
  EXPECT_EQ(p.kp_pitch, 2000.0);
  EXPECT_EQ(p.kd_pitch, 200.0);
  EXPECT_EQ(p.n_bases(), 8);
  std::string why;
  EXPECT_TRUE(p.IsValid(&why)) << why;
}

TEST(GainPolicy, EvaluateAgreesWithEachScheduledGain) {
  GainPolicy p = GainPolicy::RcfDefaults(0.45, 10);
  for (int k = 0; k < 200; ++k) {
    const double phase = 0.0317 * k;
    JointGains out;
    p.Evaluate(phase, &out);
    for (int g = 0; g < kNumJointGroups; ++g) {
      EXPECT_NEAR(out.kp[g], p.kp[g](phase), 1e-12);
      EXPECT_NEAR(out.kd[g], p.kd[g](phase), 1e-12);
    }
  }
}

TEST(GainPolicy, FlattenRoundTrip) {
  GainPolicy p;
  std::vector<double> theta = p.Flatten();
  ASSERT_EQ(static_cast<int>(theta.size()), 6 * 8 + 4);
  ASSERT_EQ(p.FlatSize(), 52);
  ASSERT_EQ(p.FlatNames().size(), theta.size());
  EXPECT_EQ(p.FlatNames()[0], "kp_haa[0]");
  EXPECT_EQ(p.FlatNames()[8], "kp_hfe[0]");
  EXPECT_EQ(p.FlatNames()[24], "kd_haa[0]");
  EXPECT_EQ(p.FlatNames()[51], "kd_pitch");
  for (size_t i = 0; i < theta.size(); ++i) theta[i] += 0.5 * i + 1;
  GainPolicy q;
  q.Unflatten(theta);
  EXPECT_EQ(q.Flatten(), theta);
  EXPECT_DOUBLE_EQ(q.kp[kHFE].weights()[3], theta[8 + 3]);
  EXPECT_DOUBLE_EQ(q.kd[kKFE].weights()[7], theta[40 + 7]);
  EXPECT_DOUBLE_EQ(q.kp_roll, theta[48]);
  EXPECT_DOUBLE_EQ(q.kd_pitch, theta[51]);
  try {
    q.Unflatten(std::vector<double>(51, 1.0));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_TRUE(Contains(e.what(), "expected 52")) << e.what();
  }
}

TEST(GainPolicy, JsonRoundTripAndChecks) {
  GainPolicy p = GainPolicy::RcfDefaults(0.35, 10);
  p.kp_roll = 1500;
  GainPolicy q;  // 8 bases
  FromJson(ToJson(p), "gains", &q);
  EXPECT_EQ(q.n_bases(), 10);
  EXPECT_EQ(q.Flatten(), p.Flatten());
  EXPECT_EQ(ToJson(q), ToJson(p));

  std::string why;
  GainPolicy bad;
  bad.kd[kKFE] = PhaseScheduledGain(7, 0.3, 6.0);
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_TRUE(Contains(why, "kd_kfe")) << why;
  bad = GainPolicy();
  std::vector<double> w = bad.kp[kHAA].weights();
  w[2] = -1;
  bad.kp[kHAA].set_weights(w);
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_TRUE(Contains(why, "kp_haa")) << why;
  bad = GainPolicy();
  bad.kd_roll = std::nan("");
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_TRUE(Contains(why, "kd_roll")) << why;
  EXPECT_THROW(FromJson(Json{{"kp_hfe", Json::array({1.0, 2.0})}}, "gains", &q), Error);
  EXPECT_THROW(FromJson(Json{{"kp_knee", 1.0}}, "gains", &q), Error);
}

TEST(GainPolicy, EvaluateDoesNotAllocate) {
  const GainPolicy p;
  JointGains out;
  double sum = 0;
  const long before = g_allocations.load();
  for (int k = 0; k < 4000; ++k) {
    p.Evaluate(0.01 * k, &out);
    sum += out.kp[kKFE] + p.kd[kHFE](0.01 * k);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(sum, 0);
}

}  // namespace
}  // namespace gaitlab
