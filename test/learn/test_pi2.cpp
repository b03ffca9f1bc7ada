// PI2 / PI^BB / PI2-CMA: convergence on functions with known minima, the weighting rule against
// its closed forms and invariances, the projection M, determinism across threads and resume.
#include "learn/pi2.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <chrono>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "lib/error.h"
#include "lib/random.h"
#include "test/expect_error.h"

namespace gaitlab {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Pi2Problem ProblemAt(const Eigen::VectorXd& start) {
  Pi2Problem p;
  p.initial_mean = start;
  return p;
}

// Runs the ask/evaluate/tell loop serially on an episodic cost of theta.
template <class F>
std::vector<Pi2UpdateSummary> RunEpisodic(Pi2Optimizer* opt, F f) {
  std::vector<Pi2UpdateSummary> out;
  while (!opt->done()) {
    const std::vector<Pi2Sample>& samples = opt->Samples();
    std::vector<Pi2RolloutCost> costs(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) costs[k] = Pi2RolloutCost::Episodic(f(samples[k].theta));
    out.push_back(opt->Update(costs));
  }
  return out;
}

double Rosenbrock(const Eigen::VectorXd& x) {
  return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
}

// ---------------------------------------------------------------------------------------------
// Convergence

TEST(Pi2, AQuadraticConvergesToItsMinimiser) {
  const Eigen::Vector3d target(2.0, -1.0, 0.5);
  Pi2Options o;
  o.updates = 200;
  o.noise_decay = 0.95;  // geometric decay to 1e-4 of the start after ~180 updates
  o.noise_floor = 1e-5;
  Pi2Optimizer opt(ProblemAt(Eigen::Vector3d(5, 5, 5)), o);
  RunEpisodic(&opt, [&](const Eigen::VectorXd& x) { return (x - target).squaredNorm(); });
  EXPECT_LT((opt.mean() - target).norm(), 1e-3) << "mean " << opt.mean().transpose();
}

TEST(Pi2, RosenbrockReachesBelow1e3WithCovarianceAdaptation) {
  Pi2Options o;
  o.updates = 400;
  o.initial_stddev = 0.5;
  o.covariance_adaptation = true;
  o.covariance_min_stddev_ratio = 1e-4;
  o.covariance_max_stddev_ratio = 2.0;  // default rollouts/reuse/learning rate otherwise
  Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(-1.2, 1.0)), o);
  RunEpisodic(&opt, Rosenbrock);
  EXPECT_LT(Rosenbrock(opt.mean()), 1e-3) << "mean " << opt.mean().transpose();
}

TEST(Pi2, TimeDependentPi2FitsATrajectoryThroughItsBasisFunctions) {
  // y_i = g_i^T theta with 6 normalised Gaussian bases over 40 steps; the target trajectory is
  // reachable (theta*), so the cost of the mean can fall to ~0.
  const int n = 6, steps = 40;
  Eigen::MatrixXd g(steps, n);
  for (int i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) / (steps - 1);
    for (int j = 0; j < n; ++j) {
      const double c = static_cast<double>(j) / (n - 1);
      g(i, j) = std::exp(-0.5 * (t - c) * (t - c) / (0.12 * 0.12));
    }
    g.row(i) /= g.row(i).sum();
  }
  Eigen::VectorXd target(n);
  target << 0.0, 1.0, -0.5, 2.0, 1.5, 0.0;
  const Eigen::VectorXd y_star = g * target;
  auto rollout = [&](const Eigen::VectorXd& theta) {
    const Eigen::VectorXd err = g * theta - y_star;
    return Pi2RolloutCost::TimeDependent(err.cwiseAbs2(), 0.0, g);
  };
  Pi2Options o;
  o.mode = "time_dependent";
  o.updates = 150;
  o.noise_decay = 0.97;
  o.noise_floor = 0.01;
  Pi2Optimizer opt(ProblemAt(Eigen::VectorXd::Zero(n)), o);
  const double initial = (g * opt.mean() - y_star).squaredNorm();
  while (!opt.done()) {
    std::vector<Pi2RolloutCost> costs;
    for (const Pi2Sample& s : opt.Samples()) costs.push_back(rollout(s.theta));
    const Pi2UpdateSummary sum = opt.Update(costs);
    ASSERT_EQ(sum.step_weights.rows(), steps);
    ASSERT_EQ(sum.step_weights.cols(), o.rollouts);
  }
  const double final_cost = (g * opt.mean() - y_star).squaredNorm();
  EXPECT_LT(final_cost, 1e-3 * initial) << "initial " << initial << ", final " << final_cost;
  EXPECT_LT((opt.mean() - target).norm(), 0.1) << "mean " << opt.mean().transpose();
}

TEST(Pi2, ParametersOfABasisThatIsNeverActiveAreNotUpdated) {
  // Two blocks (two DOFs) of two parameters; the second DOF's bases are silent in every step.
  Pi2Problem p = ProblemAt(Eigen::Vector4d(0.0, 0.0, 1.0, -1.0));
  p.block_sizes = {2, 2};
  Pi2Options o;
  o.mode = "time_dependent";
  o.updates = 5;
  Pi2Optimizer opt(p, o);
  const int steps = 10;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(steps, 4);
  for (int i = 0; i < steps; ++i) {
    g(i, 0) = 1.0 - i / 9.0;
    g(i, 1) = i / 9.0;
  }
  while (!opt.done()) {
    std::vector<Pi2RolloutCost> costs;
    for (const Pi2Sample& s : opt.Samples()) {
      const Eigen::VectorXd y = g * s.theta;  // only the first block reaches the output
      costs.push_back(Pi2RolloutCost::TimeDependent((y.array() - 1.0).square().matrix(), 0.0, g));
    }
    opt.Update(costs);
  }
  EXPECT_EQ(opt.mean()[2], 1.0);
  EXPECT_EQ(opt.mean()[3], -1.0);
  EXPECT_GT(std::abs(opt.mean()[0]) + std::abs(opt.mean()[1]), 0.1) << "the active block moved";
}

TEST(Pi2, TheControlCostPullsTheMeanTowardsZero) {
  Pi2Problem p = ProblemAt(Eigen::Vector2d(3.0, -2.0));
  p.scale = Eigen::Vector2d(1.0, 2.0);
  Pi2Options o;
  o.control_cost_weight = 1.0;  // the task cost is 0: only 1/2 theta^T R theta remains
  o.updates = 100;
  Pi2Optimizer opt(p, o);
  const std::vector<Pi2UpdateSummary> s = RunEpisodic(&opt, [](const Eigen::VectorXd&) { return 0.0; });
  // theta_k^T R theta_k / 2 with R = diag(1/scale^2) is what the summary reports as the cost.
  const Eigen::VectorXd th = Pi2Optimizer(p, o).Samples()[3].theta;
  EXPECT_NEAR(s.front().costs[3], 0.5 * (th[0] * th[0] + th[1] * th[1] / 4.0), 1e-12);
  EXPECT_LT(opt.mean().cwiseQuotient(p.scale).norm(), 0.05) << opt.mean().transpose();
}

// ---------------------------------------------------------------------------------------------
// Weights

// Two groups with their own costs: each group follows its own cost, not the total.  Group 0's
// cost has its minimum at x0 = 1, the total at x0 = -1; a single-cost PI2 would go to -1.
// No reuse: elites are ranked by the total, which here conflicts with group 0's own cost.
TEST(Pi2, EachParameterGroupFollowsItsOwnCost) {
  Pi2Problem p = ProblemAt(Eigen::Vector2d(0, 0));
  p.group_of = {0, 1};
  Pi2Options o;
  o.updates = 150;
  o.noise_decay = 0.96;
  o.noise_floor = 1e-4;
  o.initial_stddev = 0.5;
  o.reused = 0;
  Pi2Optimizer opt(p, o);
  while (!opt.done()) {
    const auto& samples = opt.Samples();
    std::vector<Pi2RolloutCost> costs(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) {
      const Eigen::VectorXd& x = samples[k].theta;
      const double own0 = (x[0] - 1) * (x[0] - 1);
      const double total = 4 * (x[0] + 1) * (x[0] + 1) + (x[1] - 2) * (x[1] - 2);
      costs[k].cost = total;
      costs[k].group_costs = Eigen::Vector2d(own0, total);
    }
    opt.Update(costs);
  }
  EXPECT_NEAR(opt.mean()[0], 1.0, 1e-2);
  EXPECT_NEAR(opt.mean()[1], 2.0, 0.05);  // slower: the total's spread is mostly x0's
}

// A group with a schedule is explored and moved only in its first updates, then held exactly.
TEST(Pi2, AGroupIsFrozenAtItsMeanAfterItsActiveUpdates) {
  Pi2Problem p = ProblemAt(Eigen::Vector3d(0, 0, 0));
  p.group_of = {0, 0, 1};
  p.group_active_updates = {5, 0};
  Pi2Options o;
  o.updates = 12;
  Pi2Optimizer opt(p, o);
  Eigen::VectorXd frozen_at;
  while (!opt.done()) {
    const int u = opt.update();
    if (u == 5) frozen_at = opt.mean();
    const auto& samples = opt.Samples();
    std::vector<Pi2RolloutCost> costs(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) {
      const Eigen::VectorXd& x = samples[k].theta;
      if (u >= 5) {
        EXPECT_EQ(x[0], frozen_at[0]) << "update " << u << " rollout " << k;
        EXPECT_EQ(x[1], frozen_at[1]) << "update " << u << " rollout " << k;
      }
      costs[k].cost = (x - Eigen::Vector3d(3, 3, 3)).squaredNorm();
    }
    opt.Update(costs);
  }
  ASSERT_EQ(frozen_at.size(), 3);
  EXPECT_NE(frozen_at[0], 0.0);  // it did move while active
  EXPECT_EQ(opt.mean()[0], frozen_at[0]);
  EXPECT_EQ(opt.mean()[1], frozen_at[1]);
  EXPECT_NE(opt.mean()[2], frozen_at[2]);  // the other group kept learning
  // The schedule survives a JSON round trip.
  const Pi2Optimizer back = Pi2Optimizer::FromJson(opt.ToJson());
  EXPECT_EQ(back.problem().group_active_updates, p.group_active_updates);
  EXPECT_EQ(back.problem().group_of, p.group_of);
}

// A held group never leaves its initial mean, in any sample, while the free group converges to
// its minimiser as it would alone; and the held set survives a JSON round trip.
TEST(Pi2, AHeldGroupStaysAtItsInitialMeanWhileTheOtherLearns) {
  const Eigen::Vector3d start(0.5, -0.5, 0);
  Pi2Problem p = ProblemAt(start);
  p.group_of = {0, 0, 1};
  p.group_held = {true, false};
  Pi2Options o;
  o.updates = 80;
  o.noise_floor = 0.05;
  Pi2Optimizer opt(p, o);
  RunEpisodic(&opt, [&](const Eigen::VectorXd& x) {
    EXPECT_EQ(x[0], start[0]);
    EXPECT_EQ(x[1], start[1]);
    return (x - Eigen::Vector3d(3, 3, 2)).squaredNorm();
  });
  EXPECT_EQ(opt.mean()[0], start[0]);
  EXPECT_EQ(opt.mean()[1], start[1]);
  EXPECT_NEAR(opt.mean()[2], 2.0, 0.05);
  EXPECT_EQ(Pi2Optimizer::FromJson(opt.ToJson()).problem().group_held, p.group_held);
  p.group_held = {true, true};
  test_util::ExpectErrorNaming([&] { Pi2Optimizer(p, o); }, {"every group is held"});
  p.group_held = {true};
  test_util::ExpectErrorNaming([&] { Pi2Optimizer(p, o); }, {"group_held", "2"});
}

// A group that starts later sits at its mean until then, and its exploration schedule starts
// afresh at its first update (the other group's has decayed by then).
TEST(Pi2, AGroupStartingLaterExploresFromItsFirstUpdateWithAFreshSchedule) {
  const Eigen::Vector2d start(0.5, -0.5);
  Pi2Problem p = ProblemAt(start);
  p.group_of = {0, 1};
  p.group_first_update = {0, 5};
  Pi2Options o;
  o.updates = 8;
  o.noise_decay = 0.9;
  Pi2Optimizer opt(p, o);
  while (!opt.done()) {
    const int u = opt.update();
    const Eigen::MatrixXd& c = opt.ScaledCovariance();
    EXPECT_DOUBLE_EQ(std::sqrt(c(0, 0)), std::pow(0.9, u));
    if (u >= 5) {
      EXPECT_DOUBLE_EQ(std::sqrt(c(1, 1)), std::pow(0.9, u - 5));
    }
    std::vector<Pi2RolloutCost> costs;
    for (const Pi2Sample& s : opt.Samples()) {
      if (u < 5) {
        EXPECT_EQ(s.theta[1], start[1]) << "update " << u;
      }
      costs.push_back(Pi2RolloutCost::Episodic((s.theta - Eigen::Vector2d(3, 3)).squaredNorm()));
    }
    opt.Update(costs);
  }
  EXPECT_NE(opt.mean()[1], start[1]);
  EXPECT_EQ(Pi2Optimizer::FromJson(opt.ToJson()).problem().group_first_update, p.group_first_update);
}

TEST(Pi2, GroupsNeedEpisodicModeAndAScheduleEntryPerGroup) {
  Pi2Problem p = ProblemAt(Eigen::Vector2d(0, 0));
  p.group_of = {0, 1};
  p.group_active_updates = {3};
  test_util::ExpectErrorNaming([&] { Pi2Optimizer(p, Pi2Options{}); }, {"group_active_updates", "2"});
  p.group_active_updates.clear();
  Pi2Options o;
  o.mode = "time_dependent";
  test_util::ExpectErrorNaming([&] { Pi2Optimizer(p, o); }, {"groups", "episodic"});
  p.group_of = {0, 2};
  test_util::ExpectErrorNaming([&] { Pi2Optimizer(p, Pi2Options{}); }, {"group 1", "no parameters"});
}

TEST(Pi2, WeightsAreInvariantToPositiveAffineChangesOfTheCost) {
  Eigen::VectorXd j(7);
  j << 3.2, -1.0, 0.7, 12.5, 0.71, 4.0, -0.3;
  const Eigen::VectorXd w = Pi2Weights(j, 10.0);
  for (double a : {1e-3, 0.5, 7.0, 1e4}) {
    for (double b : {-100.0, 0.0, 3.5, 1e3}) {
      const Eigen::VectorXd jab = (a * j.array() + b).matrix();
      const Eigen::VectorXd wab = Pi2Weights(jab, 10.0);
      // Equal up to the rounding of a J + b, amplified by h / normalised range.
      const double tol = 1e-14 + 20 * 10.0 * std::numeric_limits<double>::epsilon() *
                                     jab.cwiseAbs().maxCoeff() / (a * (j.maxCoeff() - j.minCoeff()));
      for (int k = 0; k < j.size(); ++k) EXPECT_NEAR(wab[k], w[k], tol) << "a " << a << " b " << b;
    }
  }
  // And they are not trivially uniform: the lowest cost has the highest weight.
  Eigen::Index best;
  w.maxCoeff(&best);
  EXPECT_EQ(best, 1);
  EXPECT_NEAR(w.sum(), 1.0, 1e-15);
}

TEST(Pi2, EqualCostsGiveEqualWeights) {
  for (double c : {0.0, -3.0, 1e6}) {
    const Eigen::VectorXd w = Pi2Weights(Eigen::VectorXd::Constant(8, c), 10.0);
    for (int k = 0; k < 8; ++k) EXPECT_DOUBLE_EQ(w[k], 1.0 / 8);
    EXPECT_DOUBLE_EQ(EffectiveSampleSize(w), 8.0);
  }
}

TEST(Pi2, EffectiveSampleSizeOfTenEvenlySpacedCostsMatchesTheClosedForm) {
  // Costs 0..9 normalise to i/9, so w_i = q^i / sum_l q^l with q = exp(-h/9), and
  // ESS = (sum q^i)^2 / sum q^2i = [(1 - q^10)/(1 - q)]^2 / [(1 - q^20)/(1 - q^2)]
  //     = (1 - q^10)(1 + q) / ((1 - q)(1 + q^10)).
  Eigen::VectorXd costs(10);
  for (int i = 0; i < 10; ++i) costs[i] = 3.0 + 0.25 * i;  // any evenly spaced costs
  // The rounded values quoted in the PI2 research notes, as an independent sanity anchor.
  const std::vector<std::pair<double, double>> h_and_rounded = {
      {1, 9.1}, {5, 3.7}, {10, 2.0}, {20, 1.24}};
  for (const auto& [h, rounded] : h_and_rounded) {
    const double q = std::exp(-h / 9.0);
    const double closed = (1 - std::pow(q, 10)) * (1 + q) / ((1 - q) * (1 + std::pow(q, 10)));
    const double ess = EffectiveSampleSize(Pi2Weights(costs, h));
    EXPECT_NEAR(ess, closed, 1e-12 * closed) << "h = " << h;
    EXPECT_NEAR(ess, rounded, 0.05) << "h = " << h;
  }
}

TEST(Pi2, NonFiniteCostsGetZeroWeightAndAreNeverReused) {
  Eigen::VectorXd j(4);
  j << 1.0, std::nan(""), kInf, 2.0;
  const Eigen::VectorXd w = Pi2Weights(j, 10.0);
  EXPECT_EQ(w[1], 0.0);
  EXPECT_EQ(w[2], 0.0);
  EXPECT_NEAR(w[0] + w[3], 1.0, 1e-15);
  EXPECT_GT(w[0], w[3]);

  Pi2Options o;
  o.rollouts = 4;
  o.reused = 2;
  Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(0, 0)), o);
  std::vector<Pi2RolloutCost> costs = {Pi2RolloutCost::Episodic(std::nan("")),
                                       Pi2RolloutCost::Episodic(kInf),
                                       Pi2RolloutCost::Episodic(kInf),
                                       Pi2RolloutCost::Episodic(5.0)};
  const std::vector<Pi2Sample> before = opt.Samples();
  const Pi2UpdateSummary s = opt.Update(costs);
  EXPECT_EQ(s.failed_rollouts, 3);
  EXPECT_EQ(s.best_rollout, 3);
  ASSERT_TRUE(opt.Samples()[0].reused);
  EXPECT_EQ(opt.Samples()[0].theta, before[3].theta);
  EXPECT_FALSE(opt.Samples()[1].reused);  // only one finite sample to reuse

  // Every rollout failed: mean and covariance are kept.
  Pi2Optimizer opt2(ProblemAt(Eigen::Vector2d(1, 2)), o);
  const Pi2UpdateSummary s2 = opt2.Update(std::vector<Pi2RolloutCost>(4, Pi2RolloutCost::Episodic(kInf)));
  EXPECT_EQ(s2.failed_rollouts, 4);
  EXPECT_EQ(opt2.mean(), Eigen::Vector2d(1, 2));
  EXPECT_EQ(s2.effective_sample_size, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Time-dependent pieces

TEST(Pi2, ProjectionIsIdempotentAndOfRankOne) {
  RandomStream rng(11);
  const int n = 5;
  const Eigen::VectorXd g = rng.NormalVector(n);
  Eigen::MatrixXd a(n, n);
  for (int c = 0; c < n; ++c) a.col(c) = rng.NormalVector(n);
  const Eigen::MatrixXd r_inv = a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd m = Pi2Projection(g, r_inv);
  EXPECT_LT((m * m - m).norm(), 1e-12 * m.norm());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const Eigen::VectorXd sv = svd.singularValues();
  EXPECT_GT(sv[0], 0.1);
  for (int i = 1; i < n; ++i) EXPECT_LT(sv[i], 1e-12 * sv[0]) << "singular value " << i;
  EXPECT_LT((m * (r_inv * g) - r_inv * g).norm(), 1e-12 * (r_inv * g).norm());
  EXPECT_LT((g.transpose() * m - g.transpose()).norm(), 1e-12 * g.norm());
  // No active basis: no projection.
  EXPECT_EQ(Pi2Projection(Eigen::VectorXd::Zero(n), r_inv).norm(), 0.0);
}

TEST(Pi2, TemporalAveragingOfAConstantUpdateReturnsThatUpdate) {
  RandomStream rng(12);
  const int steps = 30, n = 4;
  Eigen::VectorXd u(n);
  u << 0.3, -2.0, 1e-3, 7.0;
  Eigen::MatrixXd updates = u.transpose().replicate(steps, 1);
  Eigen::MatrixXd act(steps, n);
  for (int i = 0; i < steps; ++i)
    for (int j = 0; j < n; ++j) act(i, j) = rng.Uniform();
  const Eigen::VectorXd avg = Pi2TemporalAverage(updates, act);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(avg[j], u[j], 1e-14 * std::abs(u[j]) + 1e-300);
  // A basis that is never active gets no update.
  act.col(2).setZero();
  EXPECT_EQ(Pi2TemporalAverage(updates, act)[2], 0.0);
  // Earlier steps weigh more: an update only in step 0 beats one only in the last step.
  Eigen::MatrixXd first = Eigen::MatrixXd::Zero(steps, 1), last = first;
  first(0, 0) = 1.0;
  last(steps - 1, 0) = 1.0;
  const Eigen::MatrixXd ones = Eigen::MatrixXd::Ones(steps, 1);
  EXPECT_NEAR(Pi2TemporalAverage(first, ones)[0], steps / (steps * (steps + 1) / 2.0), 1e-15);
  EXPECT_NEAR(Pi2TemporalAverage(last, ones)[0], 1.0 / (steps * (steps + 1) / 2.0), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Sampling, bounds, schedule, reuse

TEST(Pi2, FreshSamplesAreAPureFunctionOfSeedUpdateAndRollout) {
  Pi2Problem p = ProblemAt(Eigen::Vector3d(1.0, -2.0, 3.0));
  p.scale = Eigen::Vector3d(0.1, 10.0, 2.0);
  Pi2Options o;
  o.seed = 17;
  o.initial_stddev = 0.5;
  Pi2Optimizer a(p, o), b(p, o);
  for (int k = 0; k < o.rollouts; ++k) {
    EXPECT_EQ(a.Samples()[k].theta, b.Samples()[k].theta);
    // theta = mean + initial_stddev * diag(scale) * z, z from RandomStream(seed, 1, update, k).
    const Eigen::VectorXd z = RandomStream(17, 1, 0, static_cast<std::uint32_t>(k)).NormalVector(3);
    const Eigen::VectorXd expected = p.initial_mean + 0.5 * p.scale.cwiseProduct(z);
    EXPECT_LT((a.Samples()[k].theta - expected).norm(), 1e-13) << "rollout " << k;
  }
  o.seed = 18;
  Pi2Optimizer c(p, o);
  EXPECT_NE(a.Samples()[0].theta, c.Samples()[0].theta);
  // Exploration covariance is diag(scale) C diag(scale).
  const Eigen::MatrixXd sigma = a.Covariance();
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(sigma(j, j), 0.25 * p.scale[j] * p.scale[j], 1e-15 * sigma(j, j));
}

TEST(Pi2, SamplesStayInsideTheBoundsWhetherReflectedOrClipped) {
  Pi2Problem p = ProblemAt(Eigen::Vector2d(0.0, 0.9));
  p.lower = Eigen::Vector2d(-0.1, -kInf);
  p.upper = Eigen::Vector2d(0.2, 1.0);
  for (const std::string mode : {"reflect", "clip"}) {
    Pi2Options o;
    o.bound_handling = mode;
    o.initial_stddev = 1.0;  // far wider than the box
    o.updates = 10;
    o.rollouts = 20;
    o.reused = 0;
    Pi2Optimizer opt(p, o);
    int on_bound = 0, total = 0;
    while (!opt.done()) {
      std::vector<Pi2RolloutCost> costs;
      for (const Pi2Sample& s : opt.Samples()) {
        for (int j = 0; j < 2; ++j) {
          ASSERT_GE(s.theta[j], p.lower[j]) << mode;
          ASSERT_LE(s.theta[j], p.upper[j]) << mode;
          on_bound += s.theta[j] == p.lower[j] || s.theta[j] == p.upper[j];
          ++total;
        }
        costs.push_back(Pi2RolloutCost::Episodic(-s.theta.sum()));  // pushes towards the bounds
      }
      opt.Update(costs);
      for (int j = 0; j < 2; ++j) {
        EXPECT_GE(opt.mean()[j], p.lower[j]);
        EXPECT_LE(opt.mean()[j], p.upper[j]);
      }
    }
    if (mode == "clip") {
      EXPECT_GT(on_bound, total / 4) << "clipping puts samples on the bounds";
    } else {
      EXPECT_EQ(on_bound, 0) << "reflection leaves no point mass on the bounds";
    }
  }
}

TEST(Pi2, ExplorationFollowsTheDecayScheduleDownToItsFloor) {
  for (const std::string schedule : {"constant", "geometric", "linear"}) {
    Pi2Options o;
    o.noise_schedule = schedule;
    o.initial_stddev = 2.0;
    o.noise_decay = 0.8;
    o.noise_floor = 0.15;
    o.updates = 20;
    Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(0, 0)), o);
    for (int u = 0; u < o.updates; ++u) {
      double factor = 1.0;
      if (schedule == "geometric") factor = std::pow(0.8, u);
      if (schedule == "linear") factor = 1.0 - u / 20.0;
      const double sd = 2.0 * std::max(0.15, factor);
      EXPECT_NEAR(opt.ScaledCovariance()(0, 0), sd * sd, 1e-12) << schedule << " update " << u;
      EXPECT_EQ(opt.ScaledCovariance()(0, 1), 0.0);
      std::vector<Pi2RolloutCost> costs;
      for (const Pi2Sample& s : opt.Samples()) costs.push_back(Pi2RolloutCost::Episodic(s.theta.norm()));
      opt.Update(costs);
    }
  }
}

TEST(Pi2, AdaptedCovarianceStaysWithinItsBounds) {
  Pi2Options o;
  o.covariance_adaptation = true;
  o.initial_stddev = 0.4;
  o.covariance_min_stddev_ratio = 0.2;
  o.covariance_max_stddev_ratio = 1.5;
  o.updates = 60;
  Pi2Optimizer opt(ProblemAt(Eigen::Vector3d(3, -3, 1)), o);
  double lo_seen = kInf, hi_seen = 0;
  while (!opt.done()) {
    std::vector<Pi2RolloutCost> costs;
    // Steep in x0 (shrinks that axis), linear in x1 (stretches it).
    for (const Pi2Sample& s : opt.Samples())
      costs.push_back(Pi2RolloutCost::Episodic(100 * s.theta[0] * s.theta[0] + s.theta[1]));
    opt.Update(costs);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(opt.ScaledCovariance());
    lo_seen = std::min(lo_seen, eig.eigenvalues().minCoeff());
    hi_seen = std::max(hi_seen, eig.eigenvalues().maxCoeff());
  }
  const double lo = 0.2 * 0.4, hi = 1.5 * 0.4;
  EXPECT_GE(lo_seen, lo * lo * (1 - 1e-9));
  EXPECT_LE(hi_seen, hi * hi * (1 + 1e-9));
  EXPECT_LT(lo_seen, lo * lo * 1.01) << "the lower bound was reached";
  EXPECT_GT(hi_seen, hi * hi * 0.99) << "the upper bound was reached";
}

// covariance_per_group: each group's block is the blend of its old block with the estimate from
// its *own* weights, recomputed here from the samples and the weighting rule's closed form; the
// blocks between groups are zero (the groups interleave, to catch index mix-ups). With one group
// it is plain adaptation, bit for bit; without adaptation it is refused by name.
TEST(Pi2, PerGroupAdaptationUsesEachGroupsOwnWeightsAndIsBlockDiagonal) {
  Pi2Problem p = ProblemAt(Eigen::Vector4d(0.5, -0.3, 0.2, 0.8));
  p.scale = Eigen::Vector4d(1.0, 2.0, 0.5, 1.5);
  p.group_of = {0, 1, 0, 1};
  Pi2Options o;
  o.covariance_adaptation = true;
  o.covariance_per_group = true;
  o.covariance_learning_rate = 0.3;
  o.covariance_min_stddev_ratio = 1e-3;
  o.covariance_max_stddev_ratio = 100;
  o.reused = 0;
  o.initial_stddev = 0.5;
  o.updates = 4;
  Pi2Optimizer opt(p, o);
  auto group_cost = [](const Eigen::VectorXd& x, int g) {
    return g == 0 ? (x[0] + x[2] - 1) * (x[0] + x[2] - 1) + 0.1 * x[0] * x[0] : 3 * (x[1] - 2 * x[3]) * (x[1] - 2 * x[3]);
  };
  for (int u = 0; u < 3; ++u) {
    const std::vector<Pi2Sample> samples = opt.Samples();
    const Eigen::MatrixXd before = opt.ScaledCovariance();
    const Eigen::VectorXd mean_before = opt.mean();
    std::vector<Pi2RolloutCost> costs(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) {
      const Eigen::VectorXd& x = samples[k].theta;
      costs[k].group_costs = Eigen::Vector2d(group_cost(x, 0), group_cost(x, 1));
      costs[k].cost = costs[k].group_costs.sum();
    }
    opt.Update(costs);
    const Eigen::MatrixXd after = opt.ScaledCovariance();
    for (int g = 0; g < 2; ++g) {
      const std::vector<int> idx = g == 0 ? std::vector<int>{0, 2} : std::vector<int>{1, 3};
      double lo = kInf, hi = -kInf;
      for (const Pi2RolloutCost& c : costs) lo = std::min(lo, c.group_costs[g]), hi = std::max(hi, c.group_costs[g]);
      Eigen::Matrix2d estimate = Eigen::Matrix2d::Zero();
      double wsum = 0;
      for (size_t k = 0; k < samples.size(); ++k) {
        const double w = std::exp(-o.eliteness * (costs[k].group_costs[g] - lo) / (hi - lo));
        Eigen::Vector2d e;
        for (int a = 0; a < 2; ++a) e[a] = (samples[k].theta[idx[a]] - mean_before[idx[a]]) / p.scale[idx[a]];
        estimate += w * e * e.transpose();
        wsum += w;
      }
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          const double expected = (1 - 0.3) * before(idx[a], idx[b]) + 0.3 * estimate(a, b) / wsum;
          EXPECT_NEAR(after(idx[a], idx[b]), expected, 1e-12 * (1 + std::abs(expected))) << u << " " << g;
        }
    }
    for (int a : {0, 2})
      for (int b : {1, 3}) {
        EXPECT_EQ(after(a, b), 0.0);
        EXPECT_EQ(after(b, a), 0.0);
      }
  }
  // One group: the same as plain adaptation.
  Pi2Options plain = o;
  plain.covariance_per_group = false;
  Pi2Optimizer one(ProblemAt(Eigen::Vector2d(-1, 1)), o), ref(ProblemAt(Eigen::Vector2d(-1, 1)), plain);
  RunEpisodic(&one, Rosenbrock);
  RunEpisodic(&ref, Rosenbrock);
  EXPECT_EQ(one.mean(), ref.mean());
  EXPECT_EQ(one.ScaledCovariance(), ref.ScaledCovariance());
  Pi2Options bad;
  bad.covariance_per_group = true;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("covariance_per_group"), std::string::npos) << why;
}

TEST(Pi2, ReusedSamplesAreThePreviousUpdatesBestInOrderOfCost) {
  for (bool reevaluate : {true, false}) {
    Pi2Options o;
    o.rollouts = 8;
    o.reused = 4;
    o.reevaluate_reused = reevaluate;
    Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(1, 1)), o);
    const std::vector<Pi2Sample> first = opt.Samples();
    std::vector<Pi2RolloutCost> costs;
    std::vector<double> j;
    for (const Pi2Sample& s : first) {
      j.push_back(s.theta.squaredNorm());
      costs.push_back(Pi2RolloutCost::Episodic(j.back()));
    }
    const Pi2UpdateSummary s0 = opt.Update(costs);
    EXPECT_EQ(s0.reused_rollouts, 0);
    std::vector<int> order(8);
    for (int k = 0; k < 8; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return j[a] < j[b]; });
    const std::vector<Pi2Sample>& second = opt.Samples();
    for (int r = 0; r < 4; ++r) {
      EXPECT_TRUE(second[r].reused);
      EXPECT_EQ(second[r].theta, first[order[r]].theta);
      EXPECT_EQ(second[r].origin_rollout, order[r]);
      EXPECT_EQ(second[r].origin_update, 0);
      EXPECT_EQ(second[r].needs_evaluation, reevaluate);
    }
    for (int r = 4; r < 8; ++r) EXPECT_FALSE(second[r].reused);
    // Without re-evaluation the caller's entries for reused slots are ignored.
    std::vector<Pi2RolloutCost> next;
    for (const Pi2Sample& s : second)
      next.push_back(Pi2RolloutCost::Episodic(s.needs_evaluation ? s.theta.squaredNorm() : std::nan("")));
    const Pi2UpdateSummary s1 = opt.Update(next);
    EXPECT_EQ(s1.reused_rollouts, 4);
    EXPECT_EQ(s1.failed_rollouts, 0);
    EXPECT_EQ(s1.evaluated_rollouts, reevaluate ? 8 : 4);
    if (!reevaluate) {
      for (int r = 0; r < 4; ++r) EXPECT_EQ(s1.costs[r], j[order[r]]);
    }
  }
}

TEST(Pi2, UpdateRejectsResultsOfTheWrongShape) {
  Pi2Options o;
  Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(0, 0)), o);
  EXPECT_THROW(opt.Update(std::vector<Pi2RolloutCost>(3)), Error);
  o.mode = "time_dependent";
  Pi2Optimizer td(ProblemAt(Eigen::Vector2d(0, 0)), o);
  std::vector<Pi2RolloutCost> bad(
      o.rollouts, Pi2RolloutCost::TimeDependent(Eigen::VectorXd::Ones(5), 0.0, Eigen::MatrixXd::Ones(5, 3)));
  try {
    td.Update(bad);
    ADD_FAILURE() << "no error for 5x3 activations of a 2-parameter problem";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("activations"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism and checkpoints

struct RunRecord {
  std::vector<Pi2UpdateSummary> summaries;
  Eigen::VectorXd mean;
  std::set<int> threads_used;
};

RunRecord RunOptimize(int threads) {
  Pi2Options o;
  o.updates = 25;
  o.rollouts = 12;
  o.reused = 6;
  o.covariance_adaptation = true;
  o.seed = 99;
  Pi2Optimizer opt(ProblemAt(Eigen::Vector4d(1, 2, -1, 0.5)), o);
  RunRecord rec;
  std::mutex mu;
  auto cost = [&](const Eigen::VectorXd& x, const Pi2RolloutInfo& info) {
    bool alone = false;
    {
      std::lock_guard<std::mutex> lock(mu);
      rec.threads_used.insert(info.thread);
      alone = threads > 1 && rec.threads_used.size() < 2;
    }
    // On a loaded machine one worker could take every rollout before the other starts; while
    // only one has been seen, yield a little so that both really run (results are unaffected).
    if (alone) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    // Uneven work per rollout, so that threads finish out of order.
    double acc = 0.0;
    for (int i = 0; i < 2000 * (1 + (info.rollout * 7) % 5); ++i) acc += std::sin(i * 1e-3 + x[0]);
    return Pi2RolloutCost::Episodic(Rosenbrock(x.head<2>()) + x.tail<2>().squaredNorm() + 1e-12 * acc);
  };
  rec.summaries = opt.Optimize(cost, threads);
  rec.mean = opt.mean();
  return rec;
}

TEST(Pi2, OneAndTwoThreadsGiveBitIdenticalResults) {
  const RunRecord one = RunOptimize(1), two = RunOptimize(2);
  EXPECT_EQ(one.threads_used, std::set<int>({0}));
  EXPECT_EQ(two.threads_used, std::set<int>({0, 1}));
  ASSERT_EQ(one.summaries.size(), two.summaries.size());
  for (size_t u = 0; u < one.summaries.size(); ++u) {
    EXPECT_EQ(one.summaries[u].costs, two.summaries[u].costs) << "update " << u;
    EXPECT_EQ(one.summaries[u].weights, two.summaries[u].weights) << "update " << u;
    EXPECT_EQ(one.summaries[u].covariance, two.summaries[u].covariance) << "update " << u;
  }
  EXPECT_EQ(one.mean, two.mean);
  EXPECT_NE(one.mean, one.summaries.front().mean_before) << "the run did move";
}

TEST(Pi2, AJsonRoundTripResumesToAnIdenticalResult) {
  struct Case {
    const char* name;
    std::string mode;
    bool adapt, reevaluate;
  };
  const std::vector<Case> cases = {{"episodic, adapted, re-evaluated", "episodic", true, true},
                                   {"episodic, decay, stored costs", "episodic", false, false},
                                   {"time-dependent, adapted, stored costs", "time_dependent", true, false}};
  const int n = 3, steps = 8;
  Eigen::MatrixXd g(steps, n);
  for (int i = 0; i < steps; ++i)
    for (int j = 0; j < n; ++j) g(i, j) = std::exp(-std::pow(i / 7.0 - j / 2.0, 2) / 0.1);
  for (const Case& c : cases) {
    Pi2Options o;
    o.mode = c.mode;
    o.covariance_adaptation = c.adapt;
    o.reevaluate_reused = c.reevaluate;
    o.updates = 12;
    o.seed = 5;
    Pi2Problem p = ProblemAt(Eigen::Vector3d(0.5, -0.5, 1.0));
    p.scale = Eigen::Vector3d(1.0, 0.5, 2.0);
    p.lower = Eigen::Vector3d(-kInf, -1.0, -kInf);  // an infinite bound must survive the trip
    p.names = {"a", "b", "c"};
    auto cost = [&](const Eigen::VectorXd& x, const Pi2RolloutInfo&) {
      if (c.mode == "episodic") return Pi2RolloutCost::Episodic((x - Eigen::Vector3d(1, 2, 3)).squaredNorm());
      return Pi2RolloutCost::TimeDependent((g * x).array().square().matrix() + Eigen::VectorXd::Ones(steps),
                                           x.squaredNorm(), g);
    };
    Pi2Optimizer whole(p, o);
    const std::vector<Pi2UpdateSummary> ref = whole.Optimize(cost, 1);

    Pi2Options first_half = o;
    first_half.updates = 5;
    Pi2Optimizer part(p, first_half);
    part.Optimize(cost, 1);
    Json state = part.ToJson();
    state["options"]["updates"] = o.updates;  // resume with the full budget
    const Json reread = Json::parse(state.dump());
    Pi2Optimizer resumed = Pi2Optimizer::FromJson(reread);
    EXPECT_EQ(resumed.ToJson().dump(), reread.dump()) << c.name;
    ASSERT_EQ(resumed.update(), 5) << c.name;
    for (int k = 0; k < o.rollouts; ++k)
      EXPECT_EQ(resumed.Samples()[k].theta, Pi2Optimizer::FromJson(reread).Samples()[k].theta);
    const std::vector<Pi2UpdateSummary> rest = resumed.Optimize(cost, 2);
    ASSERT_EQ(rest.size(), 7u) << c.name;
    for (size_t u = 0; u < rest.size(); ++u) {
      EXPECT_EQ(rest[u].costs, ref[u + 5].costs) << c.name << ", update " << u + 5;
      EXPECT_EQ(rest[u].mean, ref[u + 5].mean) << c.name << ", update " << u + 5;
    }
    EXPECT_EQ(resumed.mean(), whole.mean()) << c.name;
    EXPECT_EQ(resumed.ScaledCovariance(), whole.ScaledCovariance()) << c.name;
    EXPECT_EQ(resumed.problem().lower[0], -kInf);
  }
}

TEST(Pi2, ARestoredStateWithAMissingKeyIsAnErrorNamingIt) {
  Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(0, 0)), Pi2Options{});
  Json state = opt.ToJson();
  state.erase("scaled_covariance");
  try {
    Pi2Optimizer::FromJson(state);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scaled_covariance"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Options and problem validation

// The default eliteness is PI2's h = 10 (Theodorou, Buchli & Schaal, "A generalized path
// integral control approach to reinforcement learning", JMLR 2010, and dmpbbo's costs_to_weights):
// the best of the rollouts outweighs the worst by e^10, whatever the costs' scale, and the
// middle one by e^5.
TEST(Pi2, DefaultOptionsAreValidAndWeighTheBestRolloutE10TimesTheWorst) {
  std::string why;
  EXPECT_TRUE(Pi2Options{}.IsValid(&why)) << why;
  for (double scale : {1e-3, 1.0, 250.0}) {
    const Eigen::VectorXd w = Pi2Weights(scale * Eigen::Vector3d(0.0, 0.5, 1.0), Pi2Options{}.eliteness);
    EXPECT_NEAR(std::log(w[0] / w[2]), 10.0, 1e-9) << "costs x " << scale;
    EXPECT_NEAR(std::log(w[0] / w[1]), 5.0, 1e-9) << "costs x " << scale;
    EXPECT_NEAR(w.sum(), 1.0, 1e-12);
  }
}

TEST(Pi2, InvalidOptionsAreErrorsNamingTheField) {
  struct Bad {
    std::string field;
    void (*mutate)(Pi2Options*);
  };
  const std::vector<Bad> bad = {
      {"mode", [](Pi2Options* o) { o->mode = "cma"; }},
      {"rollouts", [](Pi2Options* o) { o->rollouts = 1; }},
      {"reused", [](Pi2Options* o) { o->reused = 6; }},  // > rollouts/2 with K = 10
      {"reused", [](Pi2Options* o) { o->reused = -1; }},
      {"updates", [](Pi2Options* o) { o->updates = -1; }},
      {"eliteness", [](Pi2Options* o) { o->eliteness = 0.0; }},
      {"seed", [](Pi2Options* o) { o->seed = -3; }},
      {"initial_stddev", [](Pi2Options* o) { o->initial_stddev = -1.0; }},
      {"noise_schedule", [](Pi2Options* o) { o->noise_schedule = "cosine"; }},
      {"noise_decay", [](Pi2Options* o) { o->noise_decay = 1.5; }},
      {"noise_floor", [](Pi2Options* o) { o->noise_floor = 0.0; }},
      {"covariance_learning_rate", [](Pi2Options* o) { o->covariance_learning_rate = 0.0; }},
      {"covariance_min_stddev_ratio", [](Pi2Options* o) { o->covariance_min_stddev_ratio = 0.0; }},
      {"covariance_max_stddev_ratio", [](Pi2Options* o) { o->covariance_max_stddev_ratio = 1e-3; }},
      {"bound_handling", [](Pi2Options* o) { o->bound_handling = "wrap"; }},
      {"control_cost_weight", [](Pi2Options* o) { o->control_cost_weight = -1.0; }},
  };
  for (const Bad& b : bad) {
    Pi2Options o;
    b.mutate(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << b.field;
    EXPECT_NE(why.find(b.field), std::string::npos) << "'" << why << "' should name " << b.field;
    try {
      Pi2Optimizer opt(ProblemAt(Eigen::Vector2d(0, 0)), o);
      ADD_FAILURE() << "no error for a bad " << b.field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(b.field), std::string::npos) << e.what();
    }
  }
  // Through a saved state as well.
  Json state = Pi2Optimizer(ProblemAt(Eigen::Vector2d(0, 0)), Pi2Options{}).ToJson();
  state["options"]["eliteness"] = -2.0;
  try {
    Pi2Optimizer::FromJson(state);
    ADD_FAILURE() << "no error for eliteness -2";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("eliteness"), std::string::npos) << e.what();
  }
  // And through the parameter-file path (lib/config.h), bad values and unknown keys.
  Pi2Options o;
  EXPECT_THROW(FromJson(Json{{"eliteness", -2.0}}, "pi2", &o), Error);
  try {
    FromJson(Json{{"elitness", 5.0}}, "pi2", &o);
    ADD_FAILURE() << "no error for an unknown key";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pi2.elitness"), std::string::npos) << e.what();
  }
}

TEST(Pi2, InvalidProblemsAreErrorsNamingTheParameter) {
  Pi2Problem p = ProblemAt(Eigen::Vector2d(0.0, 3.0));
  p.names = {"step_height", "frequency"};
  p.scale = Eigen::Vector2d(1.0, 0.0);
  try {
    Pi2Optimizer opt(p, Pi2Options{});
    ADD_FAILURE() << "no error for a zero scale";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frequency"), std::string::npos) << e.what();
  }
  p.scale = Eigen::Vector2d(1.0, 1.0);
  p.upper = Eigen::Vector2d(1.0, 2.0);  // initial 3.0 > upper 2.0
  try {
    Pi2Optimizer opt(p, Pi2Options{});
    ADD_FAILURE() << "no error for a start outside the bounds";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frequency"), std::string::npos) << e.what();
  }
  p.upper.resize(3);
  p.upper.setZero();
  EXPECT_THROW(Pi2Optimizer(p, Pi2Options{}), Error);
}

}  // namespace
}  // namespace gaitlab
