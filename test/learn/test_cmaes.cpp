// CMA-ES (learn/cmaes.h): Hansen's default constants, convergence on the standard test functions,
// step-size and covariance adaptation doing what they are for, groups, and exact resumption.
#include <gtest/gtest.h>

#include <cmath>

#include "learn/cmaes.h"
#include "test/expect_error.h"

namespace gaitlab {
namespace {

Pi2Problem At(const Eigen::VectorXd& start) {
  Pi2Problem p;
  p.initial_mean = start;
  return p;
}

template <class F>
void RunAll(EpisodicOptimizer* opt, F f) {
  while (!opt->done()) {
    const std::vector<Pi2Sample>& samples = opt->Samples();
    std::vector<Pi2RolloutCost> costs(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) costs[k] = Pi2RolloutCost::Episodic(f(samples[k].theta));
    opt->Update(costs);
  }
}

// n = 10 with lambda = 4 + 3 ln 10 = 10: mu = 5, weights ln(5.5) - ln i normalised, and
// mu_eff = 3.1672 (worked by hand: (sum w)^2 / sum w^2 = 3.7362^2 / 4.4072).
TEST(CmaEs, DefaultConstantsAreHansens) {
  const CmaEsOptimizer::Constants c = CmaEsOptimizer::DefaultConstants(10, 10);
  ASSERT_EQ(c.mu, 5);
  EXPECT_NEAR(c.weights.sum(), 1.0, 1e-15);
  EXPECT_NEAR(c.weights[0], 1.7047 / 3.7362, 1e-4);
  EXPECT_NEAR(c.mu_eff, 3.1672, 1e-3);
  EXPECT_NEAR(c.c_sigma, (3.1672 + 2) / (10 + 3.1672 + 5), 1e-4);
  EXPECT_NEAR(c.c_1, 2 / (11.3 * 11.3 + 3.1672), 1e-6);
  EXPECT_NEAR(c.chi_n, std::sqrt(10.0) * (1 - 1 / 40.0 + 1 / 2100.0), 1e-12);
  // E||N(0, I_10)|| = sqrt(2) Gamma(5.5) / Gamma(5) = 3.0844: the approximation is within 1e-3.
  EXPECT_NEAR(c.chi_n, std::sqrt(2.0) * std::tgamma(5.5) / std::tgamma(5.0), 1e-3);
}

TEST(CmaEs, SolvesTheSphereAndRosenbrockTo1e8) {
  CmaEsOptions o;
  o.updates = 250;
  CmaEsOptimizer sphere(At(Eigen::VectorXd::Constant(10, 3.0)), o);
  RunAll(&sphere, [](const Eigen::VectorXd& x) { return x.squaredNorm(); });
  EXPECT_LT(sphere.mean().squaredNorm(), 1e-8);

  o.updates = 1500;
  o.rollouts = 8;
  CmaEsOptimizer rosen(At(Eigen::VectorXd::Zero(4)), o);
  RunAll(&rosen, [](const Eigen::VectorXd& x) {
    double f = 0;
    for (int i = 0; i + 1 < x.size(); ++i)
      f += 100 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1 - x[i], 2);
    return f;
  });
  EXPECT_LT((rosen.mean() - Eigen::VectorXd::Ones(4)).norm(), 1e-4);
}

// On a linear function the cumulative step-size adaptation keeps growing sigma; on an
// ill-conditioned ellipsoid the covariance learns the inverse Hessian's shape.
TEST(CmaEs, StepSizeGrowsOnASlopeAndTheCovarianceLearnsTheEllipsoid) {
  CmaEsOptions o;
  o.updates = 40;
  CmaEsOptimizer slope(At(Eigen::VectorXd::Zero(5)), o);
  RunAll(&slope, [](const Eigen::VectorXd& x) { return x[0]; });
  EXPECT_GT(slope.sigma(), 20 * o.initial_stddev);

  o.updates = 300;
  CmaEsOptimizer ellipse(At(Eigen::Vector2d(1, 1)), o);
  RunAll(&ellipse, [](const Eigen::VectorXd& x) { return x[0] * x[0] + 1e4 * x[1] * x[1]; });
  const double ratio = ellipse.C()(0, 0) / ellipse.C()(1, 1);
  EXPECT_GT(ratio, 1e3);
  EXPECT_LT(ratio, 1e5);
}

TEST(CmaEs, HeldAndScheduledGroupsStayAtTheirMeans) {
  Pi2Problem p = At(Eigen::Vector3d(0.5, -0.5, 0));
  p.group_of = {0, 1, 2};
  p.group_held = {true, false, false};
  p.group_active_updates = {0, 10, 0};
  CmaEsOptions o;
  o.updates = 60;
  CmaEsOptimizer opt(p, o);
  Eigen::VectorXd at10;
  while (!opt.done()) {
    if (opt.update() == 10) at10 = opt.mean();
    std::vector<Pi2RolloutCost> costs;
    for (const Pi2Sample& s : opt.Samples()) {
      EXPECT_EQ(s.theta[0], 0.5);
      if (opt.update() >= 10) {
        EXPECT_EQ(s.theta[1], at10[1]);
      }
      costs.push_back(Pi2RolloutCost::Episodic((s.theta - Eigen::Vector3d(3, 3, 2)).squaredNorm()));
    }
    opt.Update(costs);
  }
  EXPECT_EQ(opt.mean()[0], 0.5);
  EXPECT_NE(at10[1], -0.5);
  EXPECT_EQ(opt.mean()[1], at10[1]);
  EXPECT_NEAR(opt.mean()[2], 2.0, 1e-3);
}

TEST(CmaEs, AJsonRoundTripResumesBitForBitAndFailuresRankLast) {
  Pi2Problem p = At(Eigen::Vector3d(1, 2, 3));
  p.lower = Eigen::Vector3d(-1, -1, -1);
  p.upper = Eigen::Vector3d(4, 4, 4);
  CmaEsOptions o;
  o.updates = 30;
  o.seed = 7;
  auto f = [](const Eigen::VectorXd& x) {
    return x[0] > 3.5 ? std::nan("") : (x - Eigen::Vector3d(0.3, -0.2, 0.1)).squaredNorm();
  };
  CmaEsOptimizer a(p, o);
  std::unique_ptr<EpisodicOptimizer> b;
  while (!a.done()) {
    if (a.update() == 12) b = OptimizerFromJson(a.ToJson());
    std::vector<Pi2RolloutCost> costs;
    for (const Pi2Sample& s : a.Samples()) {
      EXPECT_TRUE((s.theta.array() >= -1).all() && (s.theta.array() <= 4).all());
      costs.push_back(Pi2RolloutCost::Episodic(f(s.theta)));
    }
    a.Update(costs);
  }
  ASSERT_TRUE(b);
  RunAll(b.get(), f);
  EXPECT_EQ(b->mean(), a.mean());
  EXPECT_EQ(b->ToJson().dump(), a.ToJson().dump());
  test_util::ExpectErrorNaming([&] { OptimizerFromJson(Json{{"format", "other"}}); }, {"unknown format"});
  o.rollouts = 1;
  test_util::ExpectErrorNaming([&] { CmaEsOptimizer(p, o); }, {"rollouts"});
}

}  // namespace
}  // namespace gaitlab
