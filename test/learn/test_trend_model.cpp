// Tests of learn/trend_model.h: the constant and linear speed models against closed forms (the
// posterior of a constant under a unit prior, a least-squares line), the Gaussian density computed
// directly, brute-force leave-one-speed-out, and the noise estimate on data of known noise.
#include "learn/trend_model.h"

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace gaitlab {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

double Normal(std::mt19937& engine) {
  const double u1 = (static_cast<double>(engine()) + 0.5) / 4294967296.0;
  const double u2 = (static_cast<double>(engine()) + 0.5) / 4294967296.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// `speeds` x `replicates` rows: output 0 = 5 + noise (no trend), output 1 = 2 + 3 v + noise.
GaussianProcess Data(int speeds, int replicates, double noise_sd, std::uint32_t seed) {
  std::mt19937 engine(seed);
  GpData data;
  for (int i = 0; i < speeds; ++i) {
    const double v = 0.2 + 0.25 * i;
    for (int r = 0; r < replicates; ++r) {
      data.inputs.push_back(v);
      data.targets.push_back({5.0 + noise_sd * Normal(engine), 2.0 + 3.0 * v + noise_sd * Normal(engine)});
    }
  }
  return GaussianProcess::Fit(data);
}

// log N(y; 0, Phi Phi^T + s I) by the determinant and inverse, not a Cholesky factor.
double DirectLogDensity(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y, double s) {
  Eigen::MatrixXd K = Phi * Phi.transpose();
  K.diagonal().array() += s;
  return -0.5 * y.dot(K.inverse() * y) - 0.5 * std::log(K.determinant()) - 0.5 * y.size() * kLog2Pi;
}

TEST(PolynomialSpeedModel, ConstantModelIsThePosteriorMeanOfAConstantUnderAUnitPrior) {
  const GaussianProcess data = Data(6, 2, 0.2, 1u);
  const PolynomialSpeedModel m = PolynomialSpeedModel::Fit(data, 0);
  const double floor = data.options().noise_variance_floor;
  for (int d = 0; d < 2; ++d) {
    const Eigen::VectorXd y = data.standardised_targets().col(d);
    const double s = m.noise_variance()[d] + floor, n = static_cast<double>(y.size());
    // beta | y ~ N(sum y / (n + s), s / (n + s)), the same at every speed.
    const double mean = data.target_mean()[d] + data.target_scale()[d] * y.sum() / (n + s);
    const double var = data.target_scale()[d] * data.target_scale()[d] * s / (n + s);
    for (double v : {0.0, 0.7, 3.0}) {
      EXPECT_NEAR(m.Predict(v).mean[d], mean, 1e-12 * std::abs(mean));
      EXPECT_NEAR(m.Predict(v).variance[d], var, 1e-10 * var);
      EXPECT_NEAR(m.Predict(v, true).variance[d], var + data.target_scale()[d] * data.target_scale()[d] * s, 1e-10);
    }
    EXPECT_NEAR(m.log_marginal_likelihood()[d], DirectLogDensity(Eigen::MatrixXd::Ones(y.size(), 1), y, s), 1e-8);
  }
}

TEST(PolynomialSpeedModel, NoiseMaximisesTheMarginalLikelihood) {
  const GaussianProcess data = Data(7, 3, 0.3, 2u);
  for (int degree : {0, 1}) {
    const PolynomialSpeedModel m = PolynomialSpeedModel::Fit(data, degree);
    for (int d = 0; d < 2; ++d) {
      const double s = m.noise_variance()[d];
      auto lml = [&](double noise) {
        return PolynomialSpeedModel::WithNoise(data, degree, d == 0 ? std::vector<double>{noise, 1.0}
                                                                    : std::vector<double>{1.0, noise})
            .log_marginal_likelihood()[d];
      };
      EXPECT_GE(lml(s), lml(1.05 * s)) << "degree " << degree << " output " << d;
      EXPECT_GE(lml(s), lml(s / 1.05)) << "degree " << degree << " output " << d;
    }
  }
}

TEST(PolynomialSpeedModel, LinearModelRecoversALineAndItsNoiseFromReplicates) {
  // 10 speeds x 4 replicates, noise sd 0.3 on both outputs: the line's prediction at an unseen
  // speed is within 3 sd of its own uncertainty, and the noise sd within the sampling spread of
  // 38 degrees of freedom (factor 1.4 covers > 3 sigma).
  const GaussianProcess data = Data(10, 4, 0.3, 3u);
  const PolynomialSpeedModel m = PolynomialSpeedModel::Fit(data, 1);
  for (int d = 0; d < 2; ++d) {
    const double truth = d == 0 ? 5.0 : 2.0 + 3.0 * 1.1;
    const GpPrediction p = m.Predict(1.1);
    EXPECT_NEAR(p.mean[d], truth, 3.0 * std::sqrt(p.variance[d]) + 1e-9) << "output " << d;
    const double sd = data.target_scale()[d] * std::sqrt(m.noise_variance()[d]);
    EXPECT_GT(sd, 0.3 / 1.4);
    EXPECT_LT(sd, 0.3 * 1.4);
  }
  // The constant model cannot follow output 1's trend: its noise absorbs it (sd of a line of
  // slope 3 over 2.25 m/s: ~2), so its sd says so instead of staying at 0.3.
  const PolynomialSpeedModel c = PolynomialSpeedModel::Fit(data, 0);
  EXPECT_GT(data.target_scale()[1] * std::sqrt(c.noise_variance()[1]), 1.5);
}

TEST(PolynomialSpeedModel, LeaveOneSpeedOutEqualsRefittingWithoutThatSpeed) {
  const GaussianProcess data = Data(6, 2, 0.2, 4u);
  for (int degree : {0, 1}) {
    const PolynomialSpeedModel m = PolynomialSpeedModel::Fit(data, degree);
    const GpLooResult loo = m.LeaveOneOut();
    const int n = data.num_inputs();
    const double lo = data.inputs().minCoeff(), hi = data.inputs().maxCoeff();
    for (int d = 0; d < 2; ++d) {
      const double s = m.noise_variance()[d] + data.options().noise_variance_floor;
      const double scale = data.target_scale()[d];
      for (int out = 0; out < n; ++out) {
        // Bayesian regression on the rows at the other speeds: beta ~ N(0, I), basis as the model's.
        std::vector<int> keep;
        for (int i = 0; i < n; ++i) if (data.inputs()[i] != data.inputs()[out]) keep.push_back(i);
        auto basis = [&](double v) {
          Eigen::VectorXd phi(degree + 1);
          phi[0] = 1.0;
          if (degree == 1) phi[1] = (v - 0.5 * (lo + hi)) / (0.5 * (hi - lo));
          return phi;
        };
        Eigen::MatrixXd A = Eigen::MatrixXd::Identity(degree + 1, degree + 1);
        Eigen::VectorXd b = Eigen::VectorXd::Zero(degree + 1);
        for (int i : keep) {
          const Eigen::VectorXd phi = basis(data.inputs()[i]);
          A += phi * phi.transpose() / s;
          b += phi * data.standardised_targets()(i, d) / s;
        }
        const Eigen::MatrixXd cov = A.inverse();
        const Eigen::VectorXd phi = basis(data.inputs()[out]);
        const double mu = data.target_mean()[d] + scale * phi.dot(cov * b);
        const double var = scale * scale * (phi.dot(cov * phi) + s);
        EXPECT_NEAR(loo.mean(out, d), mu, 1e-9 * std::abs(mu)) << "degree " << degree << " row " << out;
        EXPECT_NEAR(loo.variance(out, d), var, 1e-8 * var) << "degree " << degree << " row " << out;
      }
    }
  }
}

}  // namespace
}  // namespace gaitlab
