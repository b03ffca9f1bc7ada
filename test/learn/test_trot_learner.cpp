// The trot cost and the PI2 trot learner: the cost's algebra against the seed's formulas worked by
// hand, the parameter vector's round trip, and a smoke run of the whole pipeline on HyQ (the cost
// decreases; a killed run resumes to exactly the uninterrupted result, with another thread count).
#include "learn/trot_learner.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "lib/dir_lock.h"
#include "lib/io.h"
#include "plant/robot_model.h"
#include "test/expect_error.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {


using test_util::Hyq;

TrotPolicy HyqPolicy(double speed) { return DefaultTrotPolicy(*Hyq(), Legs(*Hyq()), speed); }

std::string TempDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/gaitlab_learn_" + std::to_string(::getpid()) + "_" + name;
  std::filesystem::remove_all(d);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Cost

TEST(TrotCost, WeightedTermsFollowTheSeedsFormulas) {
  TrotCostTerms t;
  t.speed = 0.2;
  t.energy = 0.5;
  t.joint_limits = 0.03;
  t.torques = 4000;
  t.pitch_roll = 2e-4;
  t.fall = 1.5;
  t.control = 7;
  TrotCostWeights w;
  w.speed = 2;
  w.energy = 3;
  w.joint_limits = 5;
  w.torques = 1e-3;
  w.pitch_roll = 1e3;
  w.fall = 10;
  w.cpg0 = 0.25;
  w.control = 0.1;
  const TrotCost c = WeighCost(t, w);
  // phi_wcpg = 0.4 + 1.5 + 0.15 = 2.05; Phi_wcpg = 0.25 + 15 = 15.25; control 0.7
  EXPECT_DOUBLE_EQ(c.wcpg, 2.05 + 15.25 + 0.7);
  // phi_gain = 4 + phi_wcpg; Phi_gain = 0.2 + Phi_wcpg
  EXPECT_DOUBLE_EQ(c.total, 4 + 2.05 + 0.2 + 15.25 + 0.7);
  EXPECT_DOUBLE_EQ(c.torques, 4.0);
  EXPECT_DOUBLE_EQ(c.pitch_roll, 0.2);
}

TEST(TrotCost, NormalisedWeightsMakeEveryInitialTermOne) {
  TrotCostTerms t;
  t.speed = 0.14;
  t.energy = 0.42;
  t.joint_limits = 0.2;
  t.torques = 9000;
  t.pitch_roll = 3e-4;
  t.control = 28;
  const TrotCostWeights w = TrotCostWeights::Normalised(t, 10);
  const TrotCost c = WeighCost(t, w);
  for (double term : {c.speed, c.energy, c.joint_limits, c.torques, c.pitch_roll, c.control}) EXPECT_NEAR(term, 1, 1e-12);
  EXPECT_NEAR(c.total, 6, 1e-12);
  EXPECT_NEAR(w.fall, 60, 1e-12);  // a fall costs ten times the initial total
  // A term that starts below its floor is weighted by the floor, so it starts below 1.
  t.speed = 1e-6;
  const TrotCost c2 = WeighCost(t, TrotCostWeights::Normalised(t, 10));
  EXPECT_NEAR(c2.speed, 1e-6 / TrotCostFloors{}.speed, 1e-15);
  // An initial policy that falls cannot normalise.
  t.fell = true;
  test_util::ExpectErrorNaming([&] { TrotCostWeights::Normalised(t, 10); }, {"initial policy fell"});
}

TEST(TrotCost, TermsFromASummaryAreItsSteadyAverages) {
  TrotSummary s;
  s.sim_time = 6;
  s.mean_speed = 0.9;
  s.distance = 3.6;
  s.energy = 1000;
  s.weight = 800;
  s.cot = 1000 / (800 * 3.6);
  s.joint_limit_cost = 0.8;
  s.torque_sq = 40000;
  s.pitch_roll_var = 1e-4;
  const TrotCostTerms t = TermsFromSummary(s, 1.0, 6, 2);
  EXPECT_NEAR(t.speed, 0.1, 1e-12);
  EXPECT_NEAR(t.energy, 1000 / (800 * 3.6), 1e-12);
  EXPECT_NEAR(t.joint_limits, 0.2, 1e-12);  // per second of the 4 s steady part
  EXPECT_NEAR(t.torques, 10000, 1e-9);
  EXPECT_FALSE(t.fell);
  EXPECT_EQ(t.fall, 0);
  // Standing still costs the energy per metre it should have covered.
  s.distance = 0;
  s.cot = SimTK::Infinity;
  EXPECT_NEAR(TermsFromSummary(s, 1.0, 6, 2).energy, 1000 / (800 * 4.0), 1e-12);
  // A fall at 1 s (no steady part) takes the fallback terms and 1 + the lost fraction.
  TrotSummary f;
  f.fell = true;
  f.sim_time = 1.5;
  TrotCostTerms fb;
  fb.speed = 0.3;
  fb.torques = 77;
  const TrotCostTerms tf = TermsFromSummary(f, 1.0, 6, 2, &fb);
  EXPECT_TRUE(tf.fell);
  EXPECT_NEAR(tf.fall, 1 + 4.5 / 6, 1e-12);
  EXPECT_EQ(tf.speed, 0.3);
  EXPECT_EQ(tf.torques, 77);
}

// ---------------------------------------------------------------------------------------------
// Parameter space

TEST(TrotParameterSpace, VectorRoundTripAndBounds) {
  const TrotPolicy p = HyqPolicy(1.0);
  const TrotParameterSpace s = TrotParameterSpace::ForPolicy(p, LearnOptions{});
  ASSERT_EQ(s.size(), 5 + p.gains.FlatSize());
  EXPECT_EQ(s.names[0], "H");
  EXPECT_EQ(s.names[4], "V");
  EXPECT_EQ(s.group_of[4], TrotParameterSpace::kWcpgGroup);
  EXPECT_EQ(s.group_of[5], TrotParameterSpace::kGainGroup);
  for (int j = 0; j < s.size(); ++j) {
    EXPECT_LE(s.lower[j], s.initial[j]) << s.names[j];
    EXPECT_GE(s.upper[j], s.initial[j]) << s.names[j];
    EXPECT_GT(s.scale[j], 0) << s.names[j];
  }
  Eigen::VectorXd x = s.initial;
  for (int j = 0; j < s.size(); ++j) x[j] *= 1 + 0.01 * (j % 7);
  EXPECT_EQ(s.ToVector(s.ToPolicy(x)), x);
  EXPECT_EQ(s.ToPolicy(s.initial).wcpg.L, p.wcpg.L);
  // Control cost: 1/2 sum (theta/theta0)^2 over the gains = half their number at the start.
  EXPECT_NEAR(s.ControlCost(s.initial), 0.5 * p.gains.FlatSize(), 1e-12);
  Eigen::VectorXd bad = s.initial;
  bad[3] = std::nan("");
  test_util::ExpectErrorNaming([&] { s.ToPolicy(bad); }, {"'f'", "not finite"});
}

TEST(LearnOptions, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(LearnOptions{}.IsValid(&why)) << why;
  LearnOptions o;
  o.reused = 6;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("reused"), std::string::npos);
  o = LearnOptions{};
  o.settle = 7;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("settle"), std::string::npos);
  o = LearnOptions{};
  o.speed = std::nan("");
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("speed"), std::string::npos);
}

// Each learn field that feeds Pi2Options: a value out of its range is refused by the learn group's
// own validation, naming learn.<field> (not Pi2Options), and so is the learner's constructor.
TEST(LearnOptions, EveryPi2BackedFieldIsValidatedUnderItsLearnName) {
  struct Bad {
    std::string field;
    void (*mutate)(LearnOptions*);
  };
  const std::vector<Bad> bad = {
      {"rollouts", [](LearnOptions* o) { o->rollouts = 1; }},
      {"reused", [](LearnOptions* o) { o->reused = 6; }},  // > rollouts/2 with 10 rollouts
      {"reused", [](LearnOptions* o) { o->reused = -2; }},
      {"updates", [](LearnOptions* o) { o->updates = 0; }},
      {"eliteness", [](LearnOptions* o) { o->eliteness = 0.0; }},
      {"eliteness", [](LearnOptions* o) { o->eliteness = std::nan(""); }},
      {"seed", [](LearnOptions* o) { o->seed = -1; }},
      {"initial_stddev", [](LearnOptions* o) { o->initial_stddev = -1.0; }},
      {"noise_decay", [](LearnOptions* o) { o->noise_decay = 1.5; }},
      {"noise_decay", [](LearnOptions* o) { o->noise_decay = 0.0; }},
      {"noise_floor", [](LearnOptions* o) { o->noise_floor = 0.0; }},  // Pi2 needs > 0
      {"noise_floor", [](LearnOptions* o) { o->noise_floor = 1.5; }},
  };
  for (const Bad& b : bad) {
    LearnOptions o;
    b.mutate(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << b.field;
    EXPECT_NE(why.find("learn." + b.field), std::string::npos) << "'" << why << "' should name learn." << b.field;
    test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o); },
                                 {"learn." + b.field});
  }
}

// Values at the edges of what the learn group accepts build a working optimizer.
TEST(LearnOptions, EveryAcceptedValueMakesValidPi2Options) {
  const std::vector<void (*)(LearnOptions*)> edges = {
      [](LearnOptions* o) { o->noise_floor = 1.0; },   [](LearnOptions* o) { o->noise_floor = 1e-9; },
      [](LearnOptions* o) { o->noise_decay = 1.0; },   [](LearnOptions* o) { o->reused = 0; },
      [](LearnOptions* o) { o->reused = 5; },          [](LearnOptions* o) { o->rollouts = 2; },
      [](LearnOptions* o) { o->seed = 0; },            [](LearnOptions* o) { o->updates = 1; },
      [](LearnOptions* o) { o->eliteness = 1e-3; },    [](LearnOptions* o) { o->initial_stddev = 1e-3; },
  };
  for (size_t i = 0; i < edges.size(); ++i) {
    LearnOptions o;
    edges[i](&o);
    std::string why;
    ASSERT_TRUE(o.IsValid(&why)) << i << ": " << why;
    const Pi2Options po = o.ToPi2Options();
    EXPECT_TRUE(po.IsValid(&why)) << i << ": " << why;
    EXPECT_EQ(po.noise_floor, o.noise_floor);
    EXPECT_EQ(po.noise_decay, o.noise_decay);
    EXPECT_EQ(po.seed, o.seed);
    EXPECT_EQ(po.rollouts, o.rollouts);
    EXPECT_NO_THROW(TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o)) << i;
  }
}

TEST(LearnOptions, TheDefaultSettleTimeLeavesAtLeastAThirdOfTheEpisode) {
  EXPECT_EQ(LearnOptions::DefaultSettle(6.0), 2.0);  // the default episode keeps the default 2 s
  EXPECT_EQ(LearnOptions::DefaultSettle(3.0), 2.0);
  EXPECT_DOUBLE_EQ(LearnOptions::DefaultSettle(2.0), 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(LearnOptions::DefaultSettle(0.3), 0.2);
  LearnOptions o;
  o.episode = 2.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));  // settle 2 s >= episode: the message says which option to change
  EXPECT_NE(why.find("learn.settle"), std::string::npos) << why;
  o.settle = LearnOptions::DefaultSettle(o.episode);
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

// ---------------------------------------------------------------------------------------------
// Rollouts and the learner

LearnOptions SmokeOptions();
LearnOptions SmokeOptionsForLock() { return SmokeOptions(); }

TEST(TrotLearner, AnOutputFolderInUseIsRefusedNamingIt) {
  const std::string dir = TempDir("locked");
  const TrotLearner learner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), SmokeOptionsForLock());
  {
    const DirLock other_run(dir);
    test_util::ExpectErrorNaming([&] { learner.Run(dir, false, 1, false); },
                                 {dir, "in use by another gaitlab run", "pid " + std::to_string(::getpid())});
    EXPECT_FALSE(FileExists(dir + "/checkpoint.json"));
  }
  EXPECT_FALSE(FileExists(dir + "/.lock"));  // released and removed
  const DirLock again(dir);                  // free again
}

LearnOptions SmokeOptions() {
  LearnOptions o;
  o.speed = 1.0;
  o.updates = 4;
  o.rollouts = 6;
  o.reused = 3;
  o.wcpg_updates = 2;
  o.episode = 3.0;
  o.settle = 1.5;
  o.validate = 0;
  o.snapshot_every = 2;
  return o;
}

TEST(TrotLearner, AFallingRolloutIsACostlySampleNotACrash) {
  const LearnOptions o = SmokeOptions();
  const TrotLearner learner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const TrotParameterSpace& s = learner.space();
  TrotSummary sum0;
  const TrotCost c0 = learner.Rollout(s.initial, 0, TrotCostWeights{}, nullptr, &sum0);
  ASSERT_FALSE(c0.raw.fell) << sum0.message;
  const TrotCostWeights w = TrotCostWeights::Normalised(c0.raw, o.fall_penalty);
  // Joint stiffness at 1% of the RCF values: the legs fold and the trunk drops.
  Eigen::VectorXd limp = s.initial;
  for (int j = TrotParameterSpace::kNumWcpg; j < s.size(); ++j) limp[j] *= 0.01;
  TrotSummary sum;
  const TrotCost c = learner.Rollout(limp, 0, w, &c0.raw, &sum);
  EXPECT_TRUE(c.raw.fell);
  EXPECT_GE(c.raw.fall, 1.0);
  EXPECT_GT(c.total, w.fall);
  EXPECT_GT(c.total, WeighCost(c0.raw, w).total * 5);
  // Non-finite parameters are a failed sample too.
  Eigen::VectorXd nan = s.initial;
  nan[0] = std::nan("");
  const TrotCost cn = learner.Rollout(nan, 0, w, &c0.raw);
  EXPECT_TRUE(cn.raw.fell);
  EXPECT_GT(cn.total, w.fall);
}

// learn.groups: the held set leaves the run exactly where the initial policy had it, the learned
// one moves.
TEST(TrotLearner, AHeldGroupKeepsTheInitialPolicysValues) {
  for (const std::string groups : {"gains", "wcpg"}) {
    LearnOptions o = SmokeOptions();
    o.updates = 2;
    o.wcpg_updates = 2;
    o.groups = groups;
    const std::string dir = TempDir("groups_" + groups);
    const TrotLearner learner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
    const TrotParameterSpace& s = learner.space();
    const Eigen::VectorXd learned = s.ToVector(learner.Run(dir, false, 2, false).policy);
    const bool wcpg_held = groups == "gains";
    double moved_wcpg = 0, moved_gains = 0;
    for (int j = 0; j < s.size(); ++j) {
      const bool is_wcpg = j < TrotParameterSpace::kNumWcpg;
      if (is_wcpg == wcpg_held) {
        EXPECT_EQ(learned[j], s.initial[j]) << groups << " " << s.names[j];
      }
      (is_wcpg ? moved_wcpg : moved_gains) += std::abs(learned[j] - s.initial[j]);
    }
    EXPECT_GT(wcpg_held ? moved_gains : moved_wcpg, 0) << groups;
  }
  LearnOptions bad = SmokeOptions();
  bad.groups = "wcpg,stiffness";
  test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), bad); },
                               {"learn.groups", "stiffness"});
  bad.groups = "wcpg";
  bad.updates = 4;  // the WCPG schedule is 2
  test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), bad); },
                               {"learn.groups", "wcpg_updates"});
}

// learn.gain_start: the gains sit at the initial policy's values until then, and move after.
TEST(TrotLearner, TheGainsStartAtGainStart) {
  LearnOptions o = SmokeOptions();
  o.updates = 3;
  o.gain_start = 2;
  o.snapshot_every = 1;
  const TrotLearner learner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const LearnResult r = learner.Run(TempDir("gain_start"), false, 2, false);
  const TrotParameterSpace& s = learner.space();
  double moved_before = 0, moved_after = 0;
  for (int j = TrotParameterSpace::kNumWcpg; j < s.size(); ++j) {
    moved_before += std::abs(r.snapshots.at(2)[j] - s.initial[j]);
    moved_after += std::abs(r.snapshots.at(3)[j] - s.initial[j]);
  }
  EXPECT_EQ(moved_before, 0.0);
  EXPECT_GT(moved_after, 0.0);
  o.gain_start = 3;
  test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o); },
                               {"learn.gain_start"});
}

// learn.optimizer = cmaes behind the same learner: a run stopped after update 1 and resumed from
// its checkpoint (CMA-ES state) ends bit for bit where the uninterrupted run ends.
TEST(TrotLearner, ACmaEsRunResumesToTheUninterruptedResult) {
  LearnOptions o = SmokeOptions();
  o.optimizer = "cmaes";
  o.updates = 3;
  const TrotLearner full(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const LearnResult a = full.Run(TempDir("cmaes_full"), false, 2, false);
  EXPECT_NE(a.curve.back().cost.total, a.curve.front().cost.total);  // it moved
  LearnOptions stop = o;
  stop.callbacks.push_back([](const LearningCurveRow& row) {
    return row.update == 1 ? LearnCallbackReturn::kStop : LearnCallbackReturn::kContinue;
  });
  const std::string dir = TempDir("cmaes_cut");
  ASSERT_TRUE(TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), stop).Run(dir, false, 1, false).stopped);
  const LearnResult b = TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o).Run(dir, true, 1, false);
  ASSERT_EQ(b.curve.size(), a.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) EXPECT_EQ(a.curve[i].cost.total, b.curve[i].cost.total) << i;
  LearnOptions bad = SmokeOptions();
  bad.optimizer = "adam";
  test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), bad); },
                               {"learn.optimizer", "adam"});
}

// A finished run resumed with a larger learn.updates continues to exactly the longer run (the
// geometric schedule does not depend on the horizon); a smaller one is refused, naming it.
TEST(TrotLearner, AFinishedRunExtendedToMoreUpdatesIsTheLongerRun) {
  LearnOptions o = SmokeOptions();
  o.updates = 3;
  o.snapshot_every = 2;
  const std::string dir = TempDir("extend");
  const LearnResult three = TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o).Run(dir, false, 2, false);
  ASSERT_EQ(three.snapshots.count(3), 1u);  // the final snapshot, off the every-2 grid
  LearnOptions longer = o;
  longer.updates = 5;
  const LearnResult whole =
      TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), longer).Run(TempDir("extend_whole"), false, 2, false);
  const TrotLearner extender(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), longer);
  const LearnResult extended = extender.Run(dir, true, 1, false);
  EXPECT_EQ(extended.resumed_from, 3);
  ASSERT_EQ(extended.curve.size(), whole.curve.size());
  for (size_t i = 0; i < whole.curve.size(); ++i) {
    EXPECT_EQ(extended.curve[i].cost.total, whole.curve[i].cost.total) << i;
    EXPECT_EQ(extended.curve[i].stddev, whole.curve[i].stddev) << i;
  }
  EXPECT_NE(whole.curve[4].cost.total, whole.curve[3].cost.total);  // updates 3 and 4 did move the mean
  EXPECT_EQ(extender.space().ToVector(extended.policy), extender.space().ToVector(whole.policy));
  ASSERT_EQ(extended.snapshots.size(), whole.snapshots.size());
  for (const auto& [u, theta] : whole.snapshots) EXPECT_EQ(extended.snapshots.at(u), theta) << u;
  LearnOptions shorter = o;
  shorter.updates = 2;
  test_util::ExpectErrorNaming(
      [&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), shorter).Run(dir, true, 1, false); },
      {"checkpoint.json", "done 5 updates", "learn.updates = 2"});
}

// learn.randomize: every exploration rollout draws its disturbances from (seed, update, rollout),
// so the run is the same at 1 and 2 threads, and it differs from the undisturbed run while the
// noiseless rollout of update 0 (undisturbed) is the same. Bad specs are refused naming them.
TEST(TrotLearner, RandomizedRolloutsAreReproducibleAndDisturbed) {
  LearnOptions o = SmokeOptions();
  o.updates = 2;
  const LearnResult plain = TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o).Run(TempDir("rnd0"), false, 2, false);
  o.randomize = "push_lateral=-40:40,roughness=0:0.01,friction=0.6:1";
  const LearnResult a = TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o).Run(TempDir("rnd1"), false, 1, false);
  const LearnResult b = TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o).Run(TempDir("rnd2"), false, 2, false);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].cost.total, b.curve[i].cost.total) << i;
    EXPECT_EQ(a.curve[i].best_rollout_cost, b.curve[i].best_rollout_cost) << i;
  }
  EXPECT_EQ(a.curve[0].cost.total, plain.curve[0].cost.total);           // the mean's rollout: undisturbed
  EXPECT_NE(a.curve[0].best_rollout_cost, plain.curve[0].best_rollout_cost);  // the samples: disturbed
  for (const char* bad : {"lava=0:1", "push_lateral=1", "roughness=-0.1:0.1", "friction=0:1",
                                 "step_up=0:0.1,roughness=0:0.01", "latency=5:1"}) {
    LearnOptions x = SmokeOptions();
    x.randomize = bad;
    test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), x); },
                                 {"learn.randomize"});
  }
}

// learn.randomize_shared: the rollouts of one update meet one disturbance draw (common random
// numbers) while their start perturbations stay their own. Checked through the rollouts
// themselves: with the exact start, two different parameter vectors under the shared draw of
// update 1 see the same terrain, so a sample repeated at another rollout index costs the same,
// and the per-rollout draws differ; and the whole run is the same at 1 and 2 threads.
TEST(TrotLearner, SharedDisturbancesAreOneDrawPerUpdate) {
  LearnOptions o = SmokeOptions();
  o.updates = 2;
  o.randomize = "push_lateral=-40:40,roughness=0:0.01,friction=0.6:1";
  LearnOptions shared = o;
  shared.randomize_shared = true;
  const TrotLearner own(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const TrotLearner one(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), shared);
  for (int u : {0, 3}) {
    EXPECT_EQ(one.DisturbanceSeed(u, 4), one.DisturbanceSeed(u, 0));
    EXPECT_NE(own.DisturbanceSeed(u, 4), own.DisturbanceSeed(u, 0));
    EXPECT_EQ(own.DisturbanceSeed(u, 4), own.StartSeed(u, 4));
    EXPECT_NE(one.StartSeed(u, 4), one.StartSeed(u, 0));  // start perturbations stay per rollout
  }
  EXPECT_NE(one.DisturbanceSeed(1, 0), one.DisturbanceSeed(2, 0));
  const Eigen::VectorXd theta = one.space().ToVector(HyqPolicy(1.0));
  const double d0 = one.Rollout(theta, 0, TrotCostWeights{}, nullptr, nullptr, one.DisturbanceSeed(1, 0)).raw.energy;
  const double d4 = one.Rollout(theta, 0, TrotCostWeights{}, nullptr, nullptr, one.DisturbanceSeed(1, 4)).raw.energy;
  const double e4 = own.Rollout(theta, 0, TrotCostWeights{}, nullptr, nullptr, own.DisturbanceSeed(1, 4)).raw.energy;
  const double plain = one.Rollout(theta, 0, TrotCostWeights{}, nullptr).raw.energy;
  EXPECT_EQ(d0, d4);
  EXPECT_NE(d0, e4);
  EXPECT_NE(d0, plain);
  const LearnResult a = one.Run(TempDir("shr1"), false, 1, false);
  const LearnResult b = one.Run(TempDir("shr2"), false, 2, false);
  const LearnResult c = own.Run(TempDir("shr3"), false, 2, false);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) EXPECT_EQ(a.curve[i].cost.total, b.curve[i].cost.total) << i;
  EXPECT_EQ(a.curve[0].cost.total, c.curve[0].cost.total);                // the mean's rollout: undisturbed
  EXPECT_NE(a.curve[0].best_rollout_cost, c.curve[0].best_rollout_cost);  // the samples: other draws
}

// learn.randomize_draws: a sample's cost is the mean of its runs under several draws. Checked
// against the runs themselves: update 0's samples, drawn again by an optimiser on the learner's problem,
// are each run under draws 0 and 1 (their seeds from DisturbanceSeed), weighed with the weights
// normalised on the initial policy's undisturbed run, and the best mean must be the update's best
// rollout cost (while the best draw-0 cost alone is another number). Draw 0 is the single-draw
// run's, or the undisturbed run with learn.randomize_undisturbed (checked the same way); the
// run is the same at 1 and 2 threads; the options' bounds are refused naming them.
TEST(TrotLearner, SeveralDrawsPerRolloutAverageTheirCosts) {
  LearnOptions o = SmokeOptions();
  o.updates = 1;
  o.randomize = "push_lateral=-60:60,roughness=0:0.01,payload=0:30";
  LearnOptions one_draw = o;
  o.randomize_draws = 2;
  const TrotLearner two(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const TrotLearner one(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), one_draw);
  for (int u : {0, 3})
    for (int r : {0, 4}) {
      EXPECT_EQ(two.DisturbanceSeed(u, r, 0), one.DisturbanceSeed(u, r));
      EXPECT_NE(two.DisturbanceSeed(u, r, 1), two.DisturbanceSeed(u, r, 0));
      EXPECT_NE(two.DisturbanceSeed(u, r, 1), two.DisturbanceSeed(u, r, 2));
      EXPECT_NE(two.DisturbanceSeed(u, r, 1), two.DisturbanceSeed(u + 1, r, 1));
    }
  const LearnResult a = two.Run(TempDir("draws1"), false, 1, false);
  const LearnResult b = two.Run(TempDir("draws2"), false, 2, false);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].cost.total, b.curve[i].cost.total) << i;
    EXPECT_EQ(a.curve[i].best_rollout_cost, b.curve[i].best_rollout_cost) << i;
  }

  const TrotParameterSpace& space = two.space();
  const Pi2Optimizer opt(two.Problem(), o.ToPi2Options());
  const TrotCostTerms initial = two.Rollout(space.initial, 0, TrotCostWeights{}, nullptr).raw;
  const TrotCostWeights w = TrotCostWeights::Normalised(initial, o.fall_penalty);
  // With learn.randomize_undisturbed, draw 0 is the sample's undisturbed run (disturbance seed 0).
  LearnOptions u = o;
  u.randomize_undisturbed = true;
  const TrotLearner half(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), u);
  EXPECT_EQ(half.DisturbanceSeed(2, 3, 0), 0u);
  EXPECT_EQ(half.DisturbanceSeed(2, 3, 1), two.DisturbanceSeed(2, 3, 1));
  auto weighed = [&](const Eigen::VectorXd& theta, int rollout, uint64_t disturbance_seed) {
    TrotSummary summary;
    TrotCostTerms t =
        two.Rollout(theta, two.StartSeed(0, rollout), TrotCostWeights{}, nullptr, &summary, disturbance_seed).raw;
    if (t.fell && !TermsMeasurable(summary, o.settle)) CopyMeasuredTerms(initial, &t);
    return WeighCost(t, w).total;
  };
  double best_mean = 1e300, best_draw0 = 1e300, best_half = 1e300;
  for (const Pi2Sample& s : opt.Samples()) {
    ASSERT_TRUE(s.needs_evaluation);
    const double d0 = weighed(s.theta, s.rollout, two.DisturbanceSeed(0, s.rollout, 0));
    const double d1 = weighed(s.theta, s.rollout, two.DisturbanceSeed(0, s.rollout, 1));
    const double plain = weighed(s.theta, s.rollout, 0);
    best_draw0 = std::min(best_draw0, d0);
    best_mean = std::min(best_mean, (d0 + d1) / 2);
    best_half = std::min(best_half, (plain + d1) / 2);
  }
  EXPECT_NEAR(a.curve[0].best_rollout_cost, best_mean, 1e-12 * best_mean);
  EXPECT_GT(std::abs(best_draw0 - best_mean), 1e-6);
  const LearnResult h = half.Run(TempDir("draws_half"), false, 2, false);
  EXPECT_NEAR(h.curve[0].best_rollout_cost, best_half, 1e-12 * best_half);
  EXPECT_GT(std::abs(best_half - best_mean), 1e-6);

  for (const auto& [draws, randomize] : {std::pair<int, const char*>{0, "payload=0:30"}, {17, "payload=0:30"},
                                        {2, ""}}) {
    LearnOptions x = SmokeOptions();
    x.randomize_draws = draws;
    x.randomize = randomize;
    test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), x); },
                                 {"learn.randomize_draws"});
  }
  LearnOptions lone = one_draw;
  lone.randomize_undisturbed = true;  // one draw: nothing left to disturb
  test_util::ExpectErrorNaming([&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), lone); },
                               {"learn.randomize_undisturbed"});
}

// A checkpoint written before a learn option existed lacks it: it reads as the option's default,
// so the run resumes (and, cut after update 2, ends where the uninterrupted run does) -- unless
// the option is now set otherwise, which is refused naming it.
TEST(TrotLearner, ACheckpointWithoutANewerOptionResumesAtItsDefault) {
  LearnOptions o = SmokeOptions();
  o.updates = 3;
  const TrotLearner learner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const LearnResult whole = learner.Run(TempDir("old_whole"), false, 2, false);
  const std::string dir = TempDir("old_cut");
  LearnOptions cut = o;
  cut.updates = 2;
  TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), cut).Run(dir, false, 2, false);
  Json ck = Json::parse(ReadFile(dir + "/checkpoint.json"));
  ASSERT_TRUE(ck["config"]["learn"].contains("randomize_shared"));
  ck["config"]["learn"].erase("randomize_shared");  // as an older build wrote it
  WriteFileAtomic(dir + "/checkpoint.json", ck.dump());
  LearnOptions shared = cut;
  shared.randomize_shared = true;
  test_util::ExpectErrorNaming(
      [&] { TrotLearner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), shared).Run(dir, true, 1, false); },
      {"checkpoint.json", "config.learn.randomize_shared"});
  const LearnResult resumed = learner.Run(dir, true, 1, false);  // extends 2 -> 3 updates
  ASSERT_EQ(resumed.curve.size(), whole.curve.size());
  EXPECT_EQ(resumed.curve.back().cost.total, whole.curve.back().cost.total);
  EXPECT_EQ(learner.space().ToVector(resumed.policy), learner.space().ToVector(whole.policy));
}

// With every worker busy on the samples (3 fresh samples on 3 threads) an update's noiseless
// mean waits for the next batch: the checkpoint then carries it as pending. Neither the run nor a
// resume from that checkpoint (on one thread, which never defers) changes by a bit: every row
// equals the one-thread run's, and a run whose pending mean was not re-evaluated would lack a row.
TEST(TrotLearner, AMeanDeferredToTheNextBatchIsCheckpointedAndResumedExactly) {
  const LearnOptions o = SmokeOptions();
  const TrotLearner learner(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const LearnResult one = learner.Run(TempDir("defer_one"), false, 1, false);
  const std::string dir = TempDir("defer_three");
  // Copies the first checkpoint that holds a deferred mean while the run writes them.
  std::atomic<bool> done{false};
  std::string pending_checkpoint;
  std::thread watcher([&] {
    while (!done && pending_checkpoint.empty()) {
      std::string text;
      try {
        text = ReadFile(dir + "/checkpoint.json");
      } catch (const Error&) {
      }
      if (text.find("\"pending\"") != std::string::npos) pending_checkpoint = text;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  const LearnResult three = learner.Run(dir, false, 3, false);
  done = true;
  watcher.join();
  ASSERT_EQ(three.curve.size(), one.curve.size());
  for (size_t i = 0; i < one.curve.size(); ++i) {
    EXPECT_EQ(three.curve[i].update, static_cast<int>(i));
    EXPECT_EQ(three.curve[i].cost.total, one.curve[i].cost.total) << i;
    EXPECT_EQ(three.curve[i].mean_speed, one.curve[i].mean_speed) << i;
    EXPECT_EQ(three.curve[i].best_rollout_cost, one.curve[i].best_rollout_cost) << i;
  }
  EXPECT_EQ(learner.space().ToVector(three.policy), learner.space().ToVector(one.policy));
  EXPECT_FALSE(Json::parse(ReadFile(dir + "/checkpoint.json")).contains("pending"));  // the last flushes

  ASSERT_FALSE(pending_checkpoint.empty()) << "no update deferred its mean on 3 threads";
  const Json ck = Json::parse(pending_checkpoint);
  const int pending = ck.at("pending").at("row").at("update").get<int>();
  EXPECT_EQ(pending, static_cast<int>(ck.at("curve").size()));  // the rows before it are complete
  EXPECT_FALSE(ck.at("pending").at("row").contains("cost"));
  const std::string cut = TempDir("defer_cut");
  std::filesystem::create_directories(cut);
  WriteFileAtomic(cut + "/checkpoint.json", pending_checkpoint);
  const LearnResult resumed = learner.Run(cut, true, 1, false);
  EXPECT_EQ(resumed.resumed_from, pending + 1);
  ASSERT_EQ(resumed.curve.size(), one.curve.size());
  for (size_t i = 0; i < one.curve.size(); ++i) EXPECT_EQ(resumed.curve[i].cost.total, one.curve[i].cost.total) << i;
  EXPECT_EQ(learner.space().ToVector(resumed.policy), learner.space().ToVector(one.policy));
}

// The whole pipeline, small: cost decreases; a run stopped after update 1 and resumed with one
// thread gives bit-for-bit the two-thread uninterrupted result.
TEST(TrotLearner, SmokeRunDecreasesTheCostAndResumeReproducesIt) {
  const LearnOptions o = SmokeOptions();
  const std::string full_dir = TempDir("full"), cut_dir = TempDir("cut");
  const TrotLearner full(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);
  const LearnResult a = full.Run(full_dir, false, 2, false);
  ASSERT_EQ(a.curve.size(), 5u);
  EXPECT_LT(a.curve.back().cost.total, a.curve.front().cost.total);
  EXPECT_NEAR(a.curve.front().cost.total, 6.0, 1e-9);  // normalised: six terms of 1 each
  // WCPG parameters are frozen after wcpg_updates = 2: snapshots at 2 and 4 agree on them.
  ASSERT_EQ(a.snapshots.count(2), 1u);
  ASSERT_EQ(a.snapshots.count(4), 1u);
  for (int j = 0; j < TrotParameterSpace::kNumWcpg; ++j) EXPECT_EQ(a.snapshots.at(2)[j], a.snapshots.at(4)[j]);
  EXPECT_NE(a.snapshots.at(0)[0], a.snapshots.at(2)[0]);

  LearnOptions stop_at_1 = o;
  std::vector<int> seen;
  stop_at_1.callbacks.push_back([&seen](const LearningCurveRow& row) {
    seen.push_back(row.update);
    return row.update == 1 ? LearnCallbackReturn::kStop : LearnCallbackReturn::kContinue;
  });
  const TrotLearner cut(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), stop_at_1);
  const LearnResult stopped = cut.Run(cut_dir, false, 1, false);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_EQ(seen, (std::vector<int>{0, 1}));
  ASSERT_EQ(stopped.curve.size(), 2u);
  EXPECT_EQ(stopped.curve[1].cost.total, a.curve[1].cost.total);
  ASSERT_TRUE(FileExists(cut_dir + "/checkpoint.json"));
  // Without --resume an existing checkpoint is never overwritten.
  test_util::ExpectErrorNaming([&] { cut.Run(cut_dir, false, 1, false); }, {"checkpoint.json", "--resume"});
  // A kill during a checkpoint write leaves WriteFileAtomic's temporary: resume removes it (and
  // only files of that pattern).
  WriteFileAtomic(cut_dir + "/checkpoint.json.tmp.12345.0", "{\"half\": ");
  WriteFileAtomic(cut_dir + "/checkpoint.json.tmp.notes", "kept");
  const TrotLearner resumed(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), o);  // no callback
  const LearnResult b = resumed.Run(cut_dir, true, 1, false);
  EXPECT_FALSE(FileExists(cut_dir + "/checkpoint.json.tmp.12345.0"));
  EXPECT_TRUE(FileExists(cut_dir + "/checkpoint.json.tmp.notes"));
  EXPECT_FALSE(b.stopped);
  EXPECT_EQ(b.resumed_from, 2);
  ASSERT_EQ(b.curve.size(), a.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) EXPECT_EQ(a.curve[i].cost.total, b.curve[i].cost.total) << i;
  EXPECT_EQ(full.space().ToVector(a.policy), cut.space().ToVector(b.policy));

  // Outputs: policy.json loads back as the learned policy, with its speed.
  WriteLearnOutputs(full_dir, a, full.space(), o, "hyq");
  const TrotPolicy loaded = TrotPolicy::Load(full_dir + "/policy.json", HyqPolicy(1.0));
  EXPECT_EQ(full.space().ToVector(loaded), full.space().ToVector(a.policy));
  EXPECT_EQ(Json::parse(ReadFile(full_dir + "/policy.json")).at("speed").get<double>(), 1.0);
  EXPECT_TRUE(FileExists(full_dir + "/learning_curve.csv"));
  EXPECT_TRUE(FileExists(full_dir + "/impedance.csv"));

  // Resuming with other settings is refused, naming the setting.
  LearnOptions other = o;
  other.rollouts = 8;
  const TrotLearner changed(Hyq(), PlantParams{}, TrotParams{}, HyqPolicy(1.0), other);
  test_util::ExpectErrorNaming([&] { changed.Run(cut_dir, true, 1, false); }, {"other settings", "rollouts"});
}

}  // namespace
}  // namespace gaitlab
