// Tests of learn/gp.h: the GP over speed against closed forms, finite differences, functions with
// a known length scale, brute-force leave-one-out, and JSON round trips.
#include "learn/gp.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <unistd.h>

#include <gtest/gtest.h>

#include "lib/error.h"

namespace gaitlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLog2Pi = 1.8378770664093454836;

// Standard normal draws (Box-Muller over mt19937), the same on every platform.
class Normal {
 public:
  explicit Normal(std::uint32_t seed) : engine_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(engine_()) + 0.5) / 4294967296.0;
    const double u2 = (static_cast<double>(engine_()) + 0.5) / 4294967296.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::mt19937 engine_;
};

double SquaredExponential(double a, double b, double length_scale, double signal_variance) {
  const double d = a - b;
  return signal_variance * std::exp(-d * d / (2.0 * length_scale * length_scale));
}

// `count` independent draws (columns) from a zero-mean GP prior with unit signal variance and the
// given length scale, at the points `v`, by a Cholesky factor of the prior covariance.
Eigen::MatrixXd DrawFromSePrior(const std::vector<double>& v, double length_scale, int count,
                                std::uint32_t seed) {
  const int m = static_cast<int>(v.size());
  Eigen::MatrixXd K(m, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) K(i, j) = SquaredExponential(v[i], v[j], length_scale, 1.0);
  }
  K.diagonal().array() += 1e-8;  // the prior is numerically singular on a dense grid
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(K).matrixL();
  Normal normal(seed);
  Eigen::MatrixXd Z(m, count);
  for (int c = 0; c < count; ++c) {
    for (int i = 0; i < m; ++i) Z(i, c) = normal();
  }
  return L * Z;
}

// A synthetic problem with a known answer: smooth functions drawn from a GP prior with length
// scale `length_scale` on a dense grid over [0, 2] m/s, each given its own offset and amplitude,
// observed with 1%-of-amplitude noise at every 4th grid point (31 training speeds).
struct Synthetic {
  std::vector<double> grid;     // 121 points, 0..2
  Eigen::MatrixXd truth;        // grid x outputs, noise-free, original units
  GpData data;                  // training set
  double length_scale = 0.0;
};

Synthetic MakeSynthetic(const std::vector<double>& length_scales, std::uint32_t seed) {
  Synthetic s;
  for (int k = 0; k <= 120; ++k) s.grid.push_back(2.0 * k / 120.0);
  const std::vector<double> offsets = {10.0, -3.0, 0.5, 40.0};
  const std::vector<double> amplitudes = {2.0, 0.1, 5.0, 20.0};
  const int D = static_cast<int>(length_scales.size());
  s.truth.resize(static_cast<int>(s.grid.size()), D);
  for (int d = 0; d < D; ++d) {
    const Eigen::MatrixXd f = DrawFromSePrior(s.grid, length_scales[d], 1, seed + 17u * d);
    s.truth.col(d) = (offsets[d % 4] + amplitudes[d % 4] * f.col(0).array()).matrix();
  }
  Normal noise(seed + 1000u);
  for (int k = 0; k <= 120; k += 4) {
    s.data.inputs.push_back(s.grid[k]);
    std::vector<double> row;
    for (int d = 0; d < D; ++d) row.push_back(s.truth(k, d) + 0.01 * amplitudes[d % 4] * noise());
    s.data.targets.push_back(row);
  }
  for (int d = 0; d < D; ++d) s.data.output_names.push_back("p" + std::to_string(d));
  s.length_scale = length_scales[0];
  return s;
}

double GridRmse(const GaussianProcess& gp, const Synthetic& s, int d) {
  double sum = 0.0;
  for (size_t k = 0; k < s.grid.size(); ++k) {
    const double e = gp.Predict(s.grid[k]).mean[d] - s.truth(static_cast<int>(k), d);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(s.grid.size()));
}

double Range(const Eigen::VectorXd& v) { return v.maxCoeff() - v.minCoeff(); }

// Seven speeds of a smooth two-output policy, no noise.
GpData SmoothPolicy() {
  GpData data;
  for (int i = 0; i < 7; ++i) {
    const double v = 0.25 + 0.25 * i;
    data.inputs.push_back(v);
    data.targets.push_back({1.0 + 0.5 * std::sin(2.0 * v), 30.0 - 4.0 * v * v});
  }
  data.output_names = {"duty", "kp"};
  return data;
}

void ExpectErrorMentioning(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no gaitlab::Error thrown; expected one mentioning '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message '" << e.what() << "' does not mention '" << needle << "'";
  }
}

// ---------------------------------------------------------------------------------------------
TEST(GpFit, RecoversFunctionsDrawnFromItsPriorAndTheirSharedLengthScale) {
  const Synthetic s = MakeSynthetic({0.4, 0.4, 0.4}, 7u);
  const GaussianProcess gp = GaussianProcess::Fit(s.data);  // shared hyperparameters (default)
  for (int d = 0; d < 3; ++d) {
    EXPECT_LT(GridRmse(gp, s, d), 0.05 * Range(s.truth.col(d))) << "output " << d;
    EXPECT_NEAR(gp.hyperparameters(d).length_scale, 0.4, 0.3 * 0.4) << "output " << d;
    EXPECT_EQ(gp.hyperparameters(d).length_scale, gp.hyperparameters(0).length_scale);
  }
}

TEST(GpFit, RecoversEachFunctionAndItsLengthScaleWithPerOutputHyperparameters) {
  const Synthetic s = MakeSynthetic({0.4, 0.4, 0.4}, 7u);
  GpOptions options;
  options.shared_hyperparameters = false;
  const GaussianProcess gp = GaussianProcess::Fit(s.data, options);
  for (int d = 0; d < 3; ++d) {
    EXPECT_LT(GridRmse(gp, s, d), 0.05 * Range(s.truth.col(d))) << "output " << d;
    EXPECT_NEAR(gp.hyperparameters(d).length_scale, 0.4, 0.3 * 0.4) << "output " << d;
  }
}

TEST(GpFit, PerOutputHyperparametersTellAShortLengthScaleFromALongOne) {
  const Synthetic s = MakeSynthetic({0.25, 1.0}, 11u);
  GpOptions per_output;
  per_output.shared_hyperparameters = false;
  const GaussianProcess separate = GaussianProcess::Fit(s.data, per_output);
  EXPECT_LT(separate.hyperparameters(0).length_scale, separate.hyperparameters(1).length_scale);
  const GaussianProcess shared = GaussianProcess::Fit(s.data);
  EXPECT_EQ(shared.hyperparameters(0).length_scale, shared.hyperparameters(1).length_scale);
  EXPECT_EQ(shared.hyperparameters(0).noise_variance, shared.hyperparameters(1).noise_variance);
}

TEST(GpFit, SummaryReportsCeresOutcomeRestartsLikelihoodAndGradientCheck) {
  const Synthetic s = MakeSynthetic({0.4, 0.4}, 3u);
  GpOptions options;
  options.restarts = 3;
  const GaussianProcess gp = GaussianProcess::Fit(s.data, options);
  ASSERT_EQ(gp.summaries().size(), 2u);
  for (const GpFitSummary& summary : gp.summaries()) {
    EXPECT_TRUE(summary.fitted);
    EXPECT_EQ(summary.hyperparameters.length_scale, gp.hyperparameters(0).length_scale);
    EXPECT_EQ(summary.hyperparameters.noise_variance, gp.hyperparameters(0).noise_variance);
    EXPECT_FALSE(summary.constant_target);
    EXPECT_EQ(summary.termination_type, "CONVERGENCE") << summary.message;
    EXPECT_FALSE(summary.message.empty());
    EXPECT_NE(summary.brief_report.find("Ceres"), std::string::npos) << summary.brief_report;
    EXPECT_EQ(summary.starts, 4);
    EXPECT_EQ(summary.restarts, 3);
    EXPECT_GE(summary.successful_starts, 1);
    EXPECT_GE(summary.best_start, 0);
    EXPECT_LT(summary.best_start, 4);
    EXPECT_GT(summary.iterations, 0);
    EXPECT_TRUE(std::isfinite(summary.log_marginal_likelihood));
    EXPECT_LT(summary.gradient_check_error, 1e-6);
  }
  EXPECT_EQ(gp.summaries()[1].output_name, "p1");
  // The reported per-output LML is that output's own term of the summed likelihood.
  double sum = 0.0;
  Eigen::MatrixXd Y(gp.num_inputs(), 2);
  for (int d = 0; d < 2; ++d) {
    sum += gp.summaries()[d].log_marginal_likelihood;
    Y.col(d) = (gp.targets().col(d).array() - gp.target_mean()[d]) / gp.target_scale()[d];
  }
  double lml = 0.0;
  ASSERT_TRUE(GpLogMarginalLikelihood(gp.inputs(), Y, gp.hyperparameters(0).ToLog(),
                                      gp.options().noise_variance_floor, &lml, nullptr));
  EXPECT_NEAR(sum, lml, 1e-9 * std::abs(lml));
}

TEST(GpFit, TheResultIsAnOptimumOfTheLikelihoodPlusPriors) {
  const GpData data = SmoothPolicy();
  const GaussianProcess gp = GaussianProcess::Fit(data);
  // Independent evaluation of the negative log posterior around the result: no neighbour in any
  // log direction is better.
  const GpOptions& o = gp.options();
  Eigen::MatrixXd Y(gp.num_inputs(), 2);
  for (int d = 0; d < 2; ++d) {
    Y.col(d) = (gp.targets().col(d).array() - gp.target_mean()[d]) / gp.target_scale()[d];
  }
  const Eigen::Vector3d mu(std::log(o.prior_length_scale_fraction * 1.5), std::log(o.prior_signal_variance),
                           std::log(o.prior_noise_variance));
  const Eigen::Vector3d sd(o.prior_log_length_scale_sd, o.prior_log_signal_variance_sd,
                           o.prior_log_noise_variance_sd);
  auto objective = [&](const Eigen::Vector3d& t) {
    double lml = 0.0;
    EXPECT_TRUE(GpLogMarginalLikelihood(gp.inputs(), Y, t, o.noise_variance_floor, &lml, nullptr));
    return -lml + 0.5 * (t - mu).cwiseQuotient(sd).squaredNorm();
  };
  const Eigen::Vector3d best = gp.hyperparameters(0).ToLog();
  EXPECT_NEAR(objective(best), gp.summaries()[0].objective, 1e-9 * std::abs(objective(best)) + 1e-12);
  for (int j = 0; j < 3; ++j) {
    for (double step : {-1e-2, 1e-2}) {
      Eigen::Vector3d t = best;
      t[j] += step;
      EXPECT_GE(objective(t), objective(best) - 1e-9 * (1.0 + std::abs(objective(best)))) << "direction " << j << " step " << step;
    }
  }
}

// `objective` means one thing: WithHyperparameters at the fitted values reports the value Fit
// minimised (shared and per-output), not the bare -log likelihood.
TEST(GpFit, GivenHyperparametersReportTheSameObjectiveAsTheFitThatFoundThem) {
  const Synthetic s = MakeSynthetic({0.25, 1.0}, 11u);
  for (bool shared : {true, false}) {
    GpOptions o;
    o.shared_hyperparameters = shared;
    const GaussianProcess fit = GaussianProcess::Fit(s.data, o);
    std::vector<GpHyperparameters> h;
    for (int d = 0; d < fit.num_outputs(); ++d) h.push_back(fit.hyperparameters(d));
    if (shared) h.resize(1);
    const GaussianProcess given = GaussianProcess::WithHyperparameters(s.data, h, o);
    double lml_sum = 0;
    for (int d = 0; d < fit.num_outputs(); ++d) lml_sum += given.summaries()[d].log_marginal_likelihood;
    for (int d = 0; d < fit.num_outputs(); ++d) {
      const double a = fit.summaries()[d].objective, b = given.summaries()[d].objective;
      EXPECT_NEAR(b, a, 1e-9 * (1 + std::abs(a))) << "shared " << shared << " output " << d;
      // It carries the prior's penalty on top of the -log likelihood (of the group when shared).
      const double nll = -(shared ? lml_sum : given.summaries()[d].log_marginal_likelihood);
      EXPECT_GT(b - nll, 1e-6) << "shared " << shared << " output " << d;
    }
  }
}

TEST(GpFit, IsDeterministicForAGivenSeed) {
  const Synthetic s = MakeSynthetic({0.4, 0.4}, 5u);
  EXPECT_EQ(GaussianProcess::Fit(s.data).ToJson().dump(), GaussianProcess::Fit(s.data).ToJson().dump());
}

TEST(GpFit, AConstantOutputIsPredictedExactlyWithZeroVarianceAndLeftOutOfTheFit) {
  GpData data = SmoothPolicy();
  for (auto& row : data.targets) row.push_back(0.125);
  data.output_names.push_back("fixed");
  const GaussianProcess with_constant = GaussianProcess::Fit(data);
  const GaussianProcess without = GaussianProcess::Fit(SmoothPolicy());
  EXPECT_TRUE(with_constant.summaries()[2].constant_target);
  EXPECT_FALSE(with_constant.summaries()[2].fitted);
  for (double v : {0.0, 0.6, 1.1, 3.0}) {
    const GpPrediction p = with_constant.Predict(v, true);
    EXPECT_EQ(p.mean[2], 0.125);
    EXPECT_EQ(p.variance[2], 0.0);
  }
  EXPECT_EQ(with_constant.hyperparameters(0).length_scale, without.hyperparameters(0).length_scale);
}

TEST(GpFit, FindsLittleNoiseOnNoiseFreeDataAndNearlyInterpolatesIt) {
  const GpData data = SmoothPolicy();
  const GaussianProcess gp = GaussianProcess::Fit(data);
  for (int d = 0; d < 2; ++d) {
    // Noise sd below 3% of the target sd: noise-free data leave only the weak prior to hold it up.
    EXPECT_LT(gp.hyperparameters(d).noise_variance, 1e-3);
    for (int i = 0; i < gp.num_inputs(); ++i) {
      EXPECT_NEAR(gp.Predict(data.inputs[i]).mean[d], data.targets[i][d],
                  0.03 * Range(gp.targets().col(d)));
    }
  }
}

// ---------------------------------------------------------------------------------------------
TEST(GpLikelihood, EqualsTheGaussianDensityOfTheTargetsForTwoPoints) {
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 0.3, 1.1).finished();
  Eigen::MatrixXd Y(2, 2);
  Y << 0.7, -1.0, -0.2, 1.0;
  const double l = 0.5, sf2 = 1.3, sn2 = 0.2, floor = 0.01;
  const double a = sf2 + sn2 + floor, b = sf2 * std::exp(-0.8 * 0.8 / (2 * l * l));
  const double det = a * a - b * b;
  double expected = 0.0;
  for (int c = 0; c < 2; ++c) {
    const double y1 = Y(0, c), y2 = Y(1, c);
    const double quad = (a * y1 * y1 - 2 * b * y1 * y2 + a * y2 * y2) / det;
    expected += -0.5 * quad - 0.5 * std::log(det) - kLog2Pi;
  }
  double lml = 0.0;
  ASSERT_TRUE(GpLogMarginalLikelihood(x, Y, Eigen::Vector3d(std::log(l), std::log(sf2), std::log(sn2)),
                                      floor, &lml, nullptr));
  EXPECT_NEAR(lml, expected, 1e-12 * std::abs(expected));
}

// Central differences of the fourth order, (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h, at h = 1e-3:
// the truncation error is O(h^4) and the roundoff of the LML (~1e-10) divided by h stays ~1e-7 or
// below, well under the 1e-6 asked for; the two-point formula cannot reach it where the noise is small.
TEST(GpLikelihood, GradientMatchesCentralFiniteDifferencesToOnePartInAMillion) {
  Eigen::VectorXd x(8);
  Eigen::MatrixXd Y(8, 3);
  for (int i = 0; i < 8; ++i) {
    x[i] = 0.25 * (i + 1);
    Y(i, 0) = std::sin(3.0 * x[i]);
    Y(i, 1) = x[i] * x[i] - 1.5;
    Y(i, 2) = std::cos(7.0 * x[i]) + 0.1 * i;
  }
  const std::vector<Eigen::Vector3d> points = {
      {std::log(0.3), std::log(1.5), std::log(0.05)},
      {std::log(1.2), std::log(0.4), std::log(1e-3)},
      {std::log(0.6), 0.0, std::log(0.2)},
      {std::log(0.1), std::log(3.0), std::log(1e-4)},
  };
  const double floor = 1e-6, h = 1e-3;
  for (int outputs : {1, 3}) {
    const Eigen::MatrixXd Yk = Y.leftCols(outputs);
    for (const Eigen::Vector3d& t : points) {
      double f = 0.0;
      Eigen::Vector3d analytic;
      ASSERT_TRUE(GpLogMarginalLikelihood(x, Yk, t, floor, &f, &analytic));
      ASSERT_GT(analytic.cwiseAbs().maxCoeff(), 1e-2) << "a check at a stationary point proves little";
      Eigen::Vector3d numeric;
      for (int j = 0; j < 3; ++j) {
        auto f_at = [&](double offset) {
          Eigen::Vector3d u = t;
          u[j] += offset;
          double value = 0.0;
          EXPECT_TRUE(GpLogMarginalLikelihood(x, Yk, u, floor, &value, nullptr));
          return value;
        };
        numeric[j] = (f_at(-2 * h) - 8 * f_at(-h) + 8 * f_at(h) - f_at(2 * h)) / (12 * h);
      }
      const double scale = std::max(1.0, analytic.cwiseAbs().maxCoeff());
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(analytic[j], numeric[j], 1e-6 * scale) << "component " << j << ", " << outputs << " outputs";
      }
      const GpGradientCheck check = CheckGpGradient(x, Yk, t, floor, h);
      EXPECT_TRUE(check.ok);
      EXPECT_LT(check.error, 1e-6);
    }
  }
}

TEST(GpLikelihood, ReportsFailureInsteadOfThrowingWhenTheKernelIsNotPositiveDefinite) {
  // Two nearly coincident inputs, no noise, no floor: K is singular to working precision.
  const Eigen::VectorXd x = (Eigen::VectorXd(3) << 0.5, 0.5 + 1e-12, 1.0).finished();
  const Eigen::MatrixXd Y = Eigen::MatrixXd::Ones(3, 1);
  double lml = 0.0;
  EXPECT_FALSE(GpLogMarginalLikelihood(x, Y, Eigen::Vector3d(std::log(10.0), 0.0, -200.0), 0.0, &lml, nullptr));
}

// ---------------------------------------------------------------------------------------------
TEST(GpPredict, MatchesTheClosedFormForTwoTrainingPoints) {
  GpData data;
  data.inputs = {0.5, 1.5};
  data.targets = {{3.0}, {7.0}};  // standardised: mean 5, sd 2, y = (-1, +1)
  GpOptions options;
  options.noise_variance_floor = 0.0;
  GpHyperparameters h;
  h.length_scale = 0.6;
  h.signal_variance = 0.8;
  h.noise_variance = 0.05;
  const GaussianProcess gp = GaussianProcess::WithHyperparameters(data, {h}, options);
  const double a = h.signal_variance + h.noise_variance;
  const double b = SquaredExponential(0.5, 1.5, h.length_scale, h.signal_variance);
  const double det = a * a - b * b;
  for (double v : {0.2, 0.5, 1.0, 1.5, 3.0}) {
    const double k1 = SquaredExponential(v, 0.5, h.length_scale, h.signal_variance);
    const double k2 = SquaredExponential(v, 1.5, h.length_scale, h.signal_variance);
    // k^T K^-1 y and k^T K^-1 k with K^-1 = [a -b; -b a] / det, y = (-1, 1).
    const double mean_std = (k1 * (-a - b) + k2 * (b + a)) / det;
    const double quad = (a * k1 * k1 - 2 * b * k1 * k2 + a * k2 * k2) / det;
    const GpPrediction p = gp.Predict(v);
    EXPECT_NEAR(p.mean[0], 5.0 + 2.0 * mean_std, 1e-12) << "v = " << v;
    EXPECT_NEAR(p.variance[0], 4.0 * (h.signal_variance - quad), 1e-12) << "v = " << v;
    EXPECT_NEAR(gp.Predict(v, true).variance[0], 4.0 * (h.signal_variance - quad + h.noise_variance), 1e-12);
  }
  EXPECT_TRUE(gp.Extrapolates(0.2));
  EXPECT_FALSE(gp.Extrapolates(1.0));
  EXPECT_TRUE(gp.Extrapolates(3.0));
}

TEST(GpPredict, MeanInterpolatesTheTrainingPointsAsTheNoiseGoesToZero) {
  const GpData data = SmoothPolicy();
  GpOptions options;
  options.noise_variance_floor = 0.0;
  double previous_error = kInf;
  for (double noise : {1e-2, 1e-4, 1e-6, 1e-8}) {
    GpHyperparameters h;
    h.length_scale = 0.5;
    h.signal_variance = 1.0;
    h.noise_variance = noise;
    const GaussianProcess gp = GaussianProcess::WithHyperparameters(data, {h}, options);
    double error = 0.0;  // largest miss at a training point, in target standard deviations
    for (int i = 0; i < gp.num_inputs(); ++i) {
      const GpPrediction p = gp.Predict(data.inputs[i]);
      for (int d = 0; d < 2; ++d) {
        error = std::max(error, std::abs(p.mean[d] - data.targets[i][d]) / gp.target_scale()[d]);
        // Observing a point with noise variance sn2 leaves at most sn2 of latent variance there.
        const double bound = noise * gp.target_scale()[d] * gp.target_scale()[d];
        EXPECT_LE(p.variance[d], bound * (1 + 1e-6) + 1e-12) << "noise " << noise;
      }
    }
    EXPECT_LT(error, previous_error) << "noise " << noise;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 1e-4);
}

TEST(GpPredict, VarianceIsNearZeroAtTheTrainingPointsAndGrowsAwayFromThem) {
  const GpData data = SmoothPolicy();
  GpOptions options;
  options.noise_variance_floor = 0.0;
  GpHyperparameters h;
  h.length_scale = 0.3;
  h.signal_variance = 1.0;
  h.noise_variance = 1e-10;
  const GaussianProcess gp = GaussianProcess::WithHyperparameters(data, {h}, options);
  for (int d = 0; d < 2; ++d) {
    const double prior_variance = gp.target_scale()[d] * gp.target_scale()[d];
    for (int i = 0; i + 1 < gp.num_inputs(); ++i) {
      const double at_point = gp.Predict(data.inputs[i]).variance[d];
      const double between = gp.Predict(0.5 * (data.inputs[i] + data.inputs[i + 1])).variance[d];
      EXPECT_LT(at_point, 1e-8 * prior_variance);
      EXPECT_GT(between, 100.0 * at_point + 1e-12 * prior_variance);
    }
    // Away from the data it climbs monotonically back to the prior variance sf2 * scale^2.
    double previous = gp.Predict(1.75).variance[d];
    for (double v : {1.9, 2.1, 2.5, 3.0}) {
      const double var = gp.Predict(v).variance[d];
      EXPECT_GT(var, previous) << "v = " << v;
      previous = var;
    }
    EXPECT_NEAR(gp.Predict(20.0).variance[d], prior_variance, 1e-12 * prior_variance);
    EXPECT_NEAR(gp.Predict(20.0).mean[d], gp.target_mean()[d], 1e-9 * std::abs(gp.target_mean()[d]));
  }
}

// ---------------------------------------------------------------------------------------------
// Several noisy replicates at each of a few speeds, from a smooth function with known noise sd.
GpData ReplicatedData(int speeds, int replicates, double noise_sd, std::uint32_t seed) {
  Normal normal(seed);
  GpData data;
  for (int i = 0; i < speeds; ++i) {
    const double v = 0.25 * (i + 1);
    for (int r = 0; r < replicates; ++r) {
      data.inputs.push_back(v);
      data.targets.push_back({3.0 + std::sin(2.0 * v) + noise_sd * normal(), 10.0 * v + 5.0 * noise_sd * normal()});
    }
  }
  return data;
}

// Brute force: condition the GP on the rows at other speeds only (K of the kept rows, the
// standardisation held fixed), with the kept rows' mean as the offset when `reestimate`.
void ExpectLeaveSpeedOutByBruteForce(const GaussianProcess& gp, bool reestimate) {
  const GpLooResult loo = gp.LeaveOneOut(reestimate);
  const int n = gp.num_inputs();
  const double floor = gp.options().noise_variance_floor;
  for (int d = 0; d < gp.num_outputs(); ++d) {
    const GpHyperparameters& h = gp.hyperparameters(d);
    const double mean = gp.target_mean()[d], scale = gp.target_scale()[d];
    for (int out = 0; out < n; ++out) {
      std::vector<int> keep;
      for (int i = 0; i < n; ++i) {
        if (gp.inputs()[i] != gp.inputs()[out]) keep.push_back(i);
      }
      const int m = static_cast<int>(keep.size());
      Eigen::MatrixXd K(m, m);
      Eigen::VectorXd k(m), y(m);
      for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; ++b) {
          K(a, b) = SquaredExponential(gp.inputs()[keep[a]], gp.inputs()[keep[b]], h.length_scale, h.signal_variance);
        }
        K(a, a) += h.noise_variance + floor;
        k[a] = SquaredExponential(gp.inputs()[out], gp.inputs()[keep[a]], h.length_scale, h.signal_variance);
        y[a] = (gp.targets()(keep[a], d) - mean) / scale;
      }
      const double offset = reestimate ? y.mean() : 0.0;
      const Eigen::LLT<Eigen::MatrixXd> llt(K);
      const Eigen::VectorXd centred = y.array() - offset;
      const double mu = mean + scale * (offset + k.dot(llt.solve(centred)));
      const double var = scale * scale * (h.signal_variance + h.noise_variance + floor - k.dot(llt.solve(k)));
      EXPECT_NEAR(loo.mean(out, d), mu, 1e-8 * scale) << "row " << out << (reestimate ? " (re-estimated mean)" : "");
      EXPECT_NEAR(loo.variance(out, d), var, 1e-6 * var) << "row " << out;
    }
  }
}

TEST(GpLeaveOneOut, ClosedFormAgreesWithRemovingEachPointInTurn) {
  ExpectLeaveSpeedOutByBruteForce(GaussianProcess::Fit(MakeSynthetic({0.4, 0.4}, 9u).data), false);
}

TEST(GpLeaveOneOut, ErrorIsFiniteAndFarBelowTheSpreadOfTheTargets) {
  const Synthetic s = MakeSynthetic({0.4, 0.4, 0.4}, 13u);
  const GaussianProcess gp = GaussianProcess::Fit(s.data);
  const GpLooResult loo = gp.LeaveOneOut();
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(std::isfinite(loo.rmse[d]));
    EXPECT_GT(loo.rmse[d], 0.0);                          // noisy data: no point predicts itself
    EXPECT_LT(loo.rmse[d], 0.2 * gp.target_scale()[d]);  // far better than predicting the mean
    EXPECT_TRUE(std::isfinite(loo.mean_squared_z[d]));
    EXPECT_EQ(gp.summaries()[d].loo_rmse, loo.rmse[d]);
    EXPECT_EQ(gp.summaries()[d].loo_mean_squared_z, loo.mean_squared_z[d]);
  }
}

TEST(GpLeaveOneOut, ResidualsMatchTheirPredictedVarianceWhenEachOutputHasItsOwnNoise) {
  // Residual^2 / variance has expectation 1 under the model; with 31 points its mean falls well
  // inside [0.5, 2] when the noise level is fitted per output (with shared hyperparameters each
  // output's noise is a compromise in standardised units, so this is checked per output).
  const Synthetic s = MakeSynthetic({0.4, 0.4, 0.4}, 13u);
  GpOptions options;
  options.shared_hyperparameters = false;
  const GpLooResult loo = GaussianProcess::Fit(s.data, options).LeaveOneOut();
  for (int d = 0; d < 3; ++d) {
    EXPECT_GT(loo.mean_squared_z[d], 0.5) << "output " << d;
    EXPECT_LT(loo.mean_squared_z[d], 2.0) << "output " << d;
  }
}

// ---------------------------------------------------------------------------------------------
TEST(GpJson, SavedAndLoadedModelPredictsIdentically) {
  GpData data = MakeSynthetic({0.4, 0.4}, 21u).data;
  for (auto& row : data.targets) row.push_back(-2.5);  // a constant output travels too
  data.output_names.push_back("fixed");
  GpOptions options;
  options.restarts = 2;
  options.seed = 99;
  const GaussianProcess gp = GaussianProcess::Fit(data, options);
  const std::string path = ::testing::TempDir() + "/gaitlab_test_gp_model_" + std::to_string(::getpid()) + ".json";
  gp.Save(path);
  const GaussianProcess loaded = GaussianProcess::Load(path);
  ASSERT_EQ(loaded.num_outputs(), 3);
  EXPECT_EQ(loaded.output_names(), gp.output_names());
  EXPECT_EQ(loaded.options().seed, 99);
  EXPECT_EQ(loaded.options().restarts, 2);
  for (double v : {-0.5, 0.0, 0.37, 1.0, 1.999, 2.6}) {
    for (bool noise : {false, true}) {
      const GpPrediction a = gp.Predict(v, noise), b = loaded.Predict(v, noise);
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(a.mean[d], b.mean[d]) << "v = " << v;
        EXPECT_EQ(a.variance[d], b.variance[d]) << "v = " << v;
      }
    }
  }
  EXPECT_EQ(loaded.LeaveOneOut().rmse, gp.LeaveOneOut().rmse);
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(loaded.summaries()[d].brief_report, gp.summaries()[d].brief_report);
    EXPECT_EQ(loaded.summaries()[d].log_marginal_likelihood, gp.summaries()[d].log_marginal_likelihood);
    EXPECT_EQ(loaded.summaries()[d].gradient_check_error, gp.summaries()[d].gradient_check_error);
  }
  EXPECT_EQ(loaded.ToJson().dump(), gp.ToJson().dump());
}

TEST(GpJson, BrokenModelFilesAreErrorsNamingTheFileAndField) {
  const GaussianProcess gp = GaussianProcess::Fit(SmoothPolicy());
  const Json good = gp.ToJson();
  Json no_hyper = good;
  no_hyper["outputs"][1].erase("hyperparameters");
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(no_hyper, "m.json"); }, "m.json");
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(no_hyper, "m.json"); }, "outputs[1].hyperparameters");
  Json short_targets = good;
  short_targets["outputs"][0]["targets"].erase(0);
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(short_targets, "m.json"); }, "outputs[0].targets");
  Json bad_option = good;
  bad_option["options"]["restarts"] = -3;
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(bad_option, "m.json"); }, "restarts");
  Json unknown_option = good;
  unknown_option["options"]["lenght_scale"] = 1.0;
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(unknown_option, "m.json"); }, "lenght_scale");
  Json wrong_format = good;
  wrong_format["format"] = "something.else";
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(wrong_format, "m.json"); }, "format");
  ExpectErrorMentioning([] { GaussianProcess::Load("/nonexistent/gaitlab/model.json"); }, "/nonexistent/gaitlab/model.json");
}

TEST(GpJson, HugeSizesInAModelFileAreRefusedBeforeAllocating) {
  const Json good = GaussianProcess::Fit(SmoothPolicy()).ToJson();
  Json outputs = good;
  outputs["outputs"] = Json::array();
  for (size_t d = 0; d <= kGpMaxOutputs; ++d) outputs["outputs"].push_back(good["outputs"][0]);
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(outputs, "m.json"); }, "model.outputs lists 65537");
  Json inputs = good;
  inputs["inputs"] = std::vector<double>(kGpMaxInputs + 1, 1.0);
  ExpectErrorMentioning([&] { GaussianProcess::FromJson(inputs, "m.json"); }, "model.inputs has 4097 elements");
}

// ---------------------------------------------------------------------------------------------
TEST(GpInput, OneTrainingSpeedIsAnError) {
  GpData data;
  data.inputs = {1.0};
  data.targets = {{0.5, 0.2}};
  ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "at least 2");
}

TEST(GpInput, ReplicatesAreAllowedButOneDistinctSpeedIsAnError) {
  GpData data = SmoothPolicy();
  data.inputs[4] = data.inputs[1];  // a second policy learned at the speed of row 1
  const GaussianProcess gp = GaussianProcess::Fit(data);
  EXPECT_EQ(InputBlocks(data.inputs).size(), data.inputs.size() - 1);
  EXPECT_TRUE(gp.LeaveOneOut().rmse.allFinite());
  GpData same;
  same.inputs = {0.7, 0.7, 0.7 + 1e-13};
  same.targets = {{1.0}, {1.2}, {0.9}};
  ExpectErrorMentioning([&] { GaussianProcess::Fit(same); }, "at least 2 distinct inputs");
}

TEST(GpLeaveOneOut, HoldsOutEachSpeedWithAllItsReplicates) {
  const GaussianProcess gp = GaussianProcess::Fit(ReplicatedData(6, 3, 0.1, 3u));
  ExpectLeaveSpeedOutByBruteForce(gp, false);
}

TEST(GpLeaveOneOut, ReestimatingTheMeanCentresOnTheRowsAtTheOtherSpeeds) {
  ExpectLeaveSpeedOutByBruteForce(GaussianProcess::Fit(ReplicatedData(6, 3, 0.1, 4u)), true);
  ExpectLeaveSpeedOutByBruteForce(GaussianProcess::Fit(SmoothPolicy()), true);
}

TEST(GpFit, ReplicatesIdentifyTheNoiseVarianceFromData) {
  // 8 speeds x 4 replicates, noise sd 0.1 on output 0 and 0.5 on output 1 (per-output fits): the
  // fitted noise, in original units, matches the true one within the sampling spread of 24
  // residual degrees of freedom (a factor 1.6 either way covers > 3 sigma of the variance).
  GpOptions options;
  options.shared_hyperparameters = false;
  const GaussianProcess gp = GaussianProcess::Fit(ReplicatedData(8, 4, 0.1, 7u), options);
  const double truth[2] = {0.1, 0.5};
  for (int d = 0; d < 2; ++d) {
    const double sd = gp.target_scale()[d] * std::sqrt(gp.hyperparameters(d).noise_variance);
    EXPECT_GT(sd, truth[d] / 1.6) << "output " << d;
    EXPECT_LT(sd, truth[d] * 1.6) << "output " << d;
  }
}

TEST(GpInput, NonFiniteSpeedsAreAnErrorNamingTheRow) {
  for (double bad : {kNaN, kInf, -kInf}) {
    GpData data = SmoothPolicy();
    data.inputs[2] = bad;
    ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "training input 2 is not finite");
  }
}

TEST(GpInput, NonFiniteTargetsAreAnErrorNamingTheOutputAndSpeed) {
  for (double bad : {kNaN, kInf}) {
    GpData data = SmoothPolicy();
    data.targets[3][1] = bad;
    ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "'kp' (output 1) at input 1 (row 3) is not finite");
  }
}

TEST(GpInput, MismatchedTargetRowsAreAnError) {
  GpData data = SmoothPolicy();
  data.targets[5].push_back(1.0);
  ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "target row 5 (input 1.5) has 3 values, row 0 has 2");
  data = SmoothPolicy();
  data.targets.pop_back();
  ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "7 training inputs but 6 target rows");
  data = SmoothPolicy();
  for (auto& row : data.targets) row.clear();
  ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "row 0");
  data = SmoothPolicy();
  data.output_names.push_back("extra");
  ExpectErrorMentioning([&] { GaussianProcess::Fit(data); }, "3 output names for 2 outputs");
}

TEST(GpInput, PredictingAtANonFiniteSpeedOrFromAnEmptyModelIsAnError) {
  const GaussianProcess gp = GaussianProcess::Fit(SmoothPolicy());
  ExpectErrorMentioning([&] { gp.Predict(kNaN); }, "not finite");
  const GaussianProcess empty;
  ExpectErrorMentioning([&] { empty.Predict(1.0); }, "empty");
}

TEST(GpInput, GivenHyperparametersMustBeOnePerOutputOrOneForAllAndPositive) {
  GpHyperparameters h;
  ExpectErrorMentioning([&] { GaussianProcess::WithHyperparameters(SmoothPolicy(), {h, h, h}); },
                        "3 hyperparameter sets for 2 outputs");
  h.length_scale = -0.1;
  ExpectErrorMentioning([&] { GaussianProcess::WithHyperparameters(SmoothPolicy(), {h}); }, "'duty'");
}

TEST(GpOptionsValidation, EachInvalidOptionIsRejectedByName) {
  const std::vector<std::pair<std::string, std::function<void(GpOptions*)>>> cases = {
      {"restarts", [](GpOptions* o) { o->restarts = -1; }},
      {"max_iterations", [](GpOptions* o) { o->max_iterations = 0; }},
      {"function_tolerance", [](GpOptions* o) { o->function_tolerance = kNaN; }},
      {"gradient_tolerance", [](GpOptions* o) { o->gradient_tolerance = -1.0; }},
      {"parameter_tolerance", [](GpOptions* o) { o->parameter_tolerance = -1.0; }},
      {"prior_length_scale_fraction", [](GpOptions* o) { o->prior_length_scale_fraction = 0.0; }},
      {"prior_log_length_scale_sd", [](GpOptions* o) { o->prior_log_length_scale_sd = -1.0; }},
      {"prior_signal_variance", [](GpOptions* o) { o->prior_signal_variance = kInf; }},
      {"prior_log_signal_variance_sd", [](GpOptions* o) { o->prior_log_signal_variance_sd = 0.0; }},
      {"prior_noise_variance", [](GpOptions* o) { o->prior_noise_variance = -0.01; }},
      {"prior_log_noise_variance_sd", [](GpOptions* o) { o->prior_log_noise_variance_sd = 0.0; }},
      {"restart_spread", [](GpOptions* o) { o->restart_spread = 0.0; }},
      {"noise_variance_floor", [](GpOptions* o) { o->noise_variance_floor = -1e-9; }},
      {"gradient_check_step", [](GpOptions* o) { o->gradient_check_step = 0.0; }},
  };
  EXPECT_TRUE(GpOptions{}.IsValid(nullptr));
  for (const auto& [field, spoil] : cases) {
    GpOptions options;
    spoil(&options);
    std::string why;
    EXPECT_FALSE(options.IsValid(&why)) << field;
    EXPECT_EQ(why.rfind(field + " ", 0), 0u) << "'" << why << "' should start with " << field;
    ExpectErrorMentioning([&] { GaussianProcess::Fit(SmoothPolicy(), options); }, "GpOptions: " + field);
  }
}

TEST(GpOptionsValidation, OptionsRoundTripThroughTheParameterGroupHelpers) {
  GpOptions options;
  options.shared_hyperparameters = false;
  options.restarts = 7;
  options.prior_noise_variance = 0.05;
  GpOptions back;
  FromJson(ToJson(options), "gp", &back);
  EXPECT_FALSE(back.shared_hyperparameters);
  EXPECT_EQ(back.restarts, 7);
  EXPECT_EQ(back.prior_noise_variance, 0.05);
  ExpectErrorMentioning([&] { ApplyOverride("gp", "restarts", "-2", &back); }, "restarts");
}

}  // namespace
}  // namespace gaitlab
