// Gaussian-process regression over speed: likelihood, Ceres fit, prediction, LOO, JSON.
#include "learn/gp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <random>

#include <ceres/ceres.h>

#include "lib/format.h"
#include "lib/io.h"
#include "lib/json.h"
#include "lib/math.h"

namespace gaitlab {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2 pi)
// Log hyperparameters beyond this are rejected by the objective (exp(50) ~ 5e21): the line search
// then backs off instead of overflowing the kernel.
constexpr double kMaxAbsLogHyper = 50.0;
// Two inputs closer than this (relative to max(1, |v|)) are the same input.
constexpr double kDuplicateTolerance = 1e-9;
// An output whose standard deviation is below this fraction of |mean| (or exactly 0) is constant.
constexpr double kConstantTolerance = 1e-12;

// Each block of rows predicted from the rows outside it, centred on their own mean: y ~ N(m 1, K)
// with m the mean of the remaining rows (K with the noise on its diagonal).  Fills the residual
// y_I - E[y_I | y_rest] and its variance for every row.
void ConditionOnOtherBlocks(const Eigen::MatrixXd& K, const Eigen::VectorXd& y,
                            const std::vector<std::vector<Eigen::Index>>& blocks, Eigen::VectorXd* residual,
                            Eigen::VectorXd* variance) {
  const Eigen::Index n = y.size();
  residual->setZero(n);
  variance->setZero(n);
  for (const auto& held : blocks) {
    std::vector<Eigen::Index> rest;
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::find(held.begin(), held.end(), i) == held.end()) rest.push_back(i);
    const Eigen::Index m = static_cast<Eigen::Index>(rest.size()), k = static_cast<Eigen::Index>(held.size());
    Eigen::MatrixXd K_rr(m, m), K_hr(k, m);
    Eigen::VectorXd y_r(m);
    for (Eigen::Index a = 0; a < m; ++a) {
      y_r[a] = y[rest[a]];
      for (Eigen::Index b = 0; b < m; ++b) K_rr(a, b) = K(rest[a], rest[b]);
      for (Eigen::Index b = 0; b < k; ++b) K_hr(b, a) = K(held[b], rest[a]);
    }
    const double offset = y_r.mean();  // what the held-out speed's prediction reverts to
    const Eigen::LLT<Eigen::MatrixXd> llt(K_rr);
    const Eigen::VectorXd mu = (K_hr * llt.solve((y_r.array() - offset).matrix())).array() + offset;
    const Eigen::MatrixXd explained = K_hr * llt.solve(K_hr.transpose());
    for (Eigen::Index b = 0; b < k; ++b) {
      (*residual)[held[b]] = y[held[b]] - mu[b];
      (*variance)[held[b]] = std::max(K(held[b], held[b]) - explained(b, b), 1e-300);
    }
  }
}

std::string OutputLabel(const std::vector<std::string>& names, size_t d) {
  if (d < names.size() && !names[d].empty()) return "'" + names[d] + "' (output " + std::to_string(d) + ")";
  return "output " + std::to_string(d);
}

// Squared distances and the noise-free kernel matrix of a 1-D input set.
void KernelMatrices(const Eigen::VectorXd& x, double length_scale, double signal_variance,
                    Eigen::MatrixXd* D2, Eigen::MatrixXd* Kf) {
  const Eigen::Index n = x.size();
  D2->resize(n, n);
  Kf->resize(n, n);
  const double inv_two_l2 = 0.5 / (length_scale * length_scale);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = x[i] - x[j];
      (*D2)(i, j) = d * d;
      (*Kf)(i, j) = signal_variance * std::exp(-d * d * inv_two_l2);
    }
  }
}

Eigen::VectorXd KernelVector(const Eigen::VectorXd& x, double input, const GpHyperparameters& h) {
  const double inv_two_l2 = 0.5 / (h.length_scale * h.length_scale);
  Eigen::VectorXd k(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double d = input - x[i];
    k[i] = h.signal_variance * std::exp(-d * d * inv_two_l2);
  }
  return k;
}

// Log-normal priors in log-hyperparameter coordinates: theta_j ~ N(mu_j, sd_j^2).
struct LogPrior {
  Eigen::Vector3d mu;
  Eigen::Vector3d sd;
};

LogPrior MakePrior(const GpOptions& o, double input_span) {
  LogPrior p;
  p.mu << std::log(o.prior_length_scale_fraction * input_span), std::log(o.prior_signal_variance),
      std::log(o.prior_noise_variance);
  p.sd << o.prior_log_length_scale_sd, o.prior_log_signal_variance_sd, o.prior_log_noise_variance_sd;
  return p;
}

// Negative log posterior (up to a constant) of the log hyperparameters, for Ceres.
class NegativeLogPosterior final : public ceres::FirstOrderFunction {
 public:
  NegativeLogPosterior(Eigen::VectorXd x, Eigen::MatrixXd Y, LogPrior prior, double noise_floor)
      : x_(std::move(x)), Y_(std::move(Y)), prior_(std::move(prior)), noise_floor_(noise_floor) {}

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const Eigen::Vector3d theta(parameters[0], parameters[1], parameters[2]);
    if (!theta.allFinite() || theta.cwiseAbs().maxCoeff() > kMaxAbsLogHyper) return false;
    double lml = 0.0;
    Eigen::Vector3d g_lml;
    if (!GpLogMarginalLikelihood(x_, Y_, theta, noise_floor_, &lml, gradient ? &g_lml : nullptr)) {
      return false;
    }
    const Eigen::Vector3d z = (theta - prior_.mu).cwiseQuotient(prior_.sd);
    *cost = -lml + 0.5 * z.squaredNorm();
    if (gradient) {
      const Eigen::Vector3d g = -g_lml + z.cwiseQuotient(prior_.sd);
      for (int j = 0; j < 3; ++j) gradient[j] = g[j];
    }
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return 3; }

 private:
  Eigen::VectorXd x_;
  Eigen::MatrixXd Y_;
  LogPrior prior_;
  double noise_floor_;
};

// Standard normal draws from mt19937 by Box-Muller, so restarts are the same on every platform
// (std::normal_distribution is not specified bit for bit).
class NormalSampler {
 public:
  explicit NormalSampler(int seed) : engine_(static_cast<std::uint32_t>(seed)) {}
  double Next() {
    const double u1 = (static_cast<double>(engine_()) + 0.5) / 4294967296.0;
    const double u2 = (static_cast<double>(engine_()) + 0.5) / 4294967296.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937 engine_;
};

std::vector<Eigen::Vector3d> StartingPoints(const GpOptions& o, const LogPrior& prior) {
  std::vector<Eigen::Vector3d> starts{prior.mu};
  NormalSampler normal(o.seed);
  for (int k = 0; k < o.restarts; ++k) {
    Eigen::Vector3d theta;
    for (int j = 0; j < 3; ++j) {
      const double z = std::clamp(normal.Next(), -o.restart_spread, o.restart_spread);
      theta[j] = prior.mu[j] + prior.sd[j] * z;
    }
    starts.push_back(theta);
  }
  return starts;
}

Json HyperToJson(const GpHyperparameters& h) {
  return Json{{"length_scale", h.length_scale},
              {"signal_variance", h.signal_variance},
              {"noise_variance", h.noise_variance}};
}
GpHyperparameters HyperFromJson(const Json& j, const std::string& where) {
  GpHyperparameters h;
  h.length_scale = JsonNumber(j, "length_scale", where);
  h.signal_variance = JsonNumber(j, "signal_variance", where);
  h.noise_variance = JsonNumber(j, "noise_variance", where);
  Require(h.length_scale > 0 && h.signal_variance > 0 && h.noise_variance >= 0,
          where + ": length_scale and signal_variance must be > 0, noise_variance >= 0");
  return h;
}

Json SummaryToJson(const GpFitSummary& s) {
  return Json{{"constant_target", s.constant_target},
              {"fitted", s.fitted},
              {"log_marginal_likelihood", s.log_marginal_likelihood},
              {"objective", s.objective},
              {"termination_type", s.termination_type},
              {"message", s.message},
              {"brief_report", s.brief_report},
              {"starts", s.starts},
              {"restarts", s.restarts},
              {"successful_starts", s.successful_starts},
              {"best_start", s.best_start},
              {"iterations", s.iterations},
              {"gradient_check_error", s.gradient_check_error},
              {"loo_rmse", s.loo_rmse},
              {"loo_mean_squared_z", s.loo_mean_squared_z}};
}
void SummaryFromJson(const Json& j, const std::string& where, GpFitSummary* s) {
  s->constant_target = JsonBool(j, "constant_target", where);
  s->fitted = JsonBool(j, "fitted", where);
  s->log_marginal_likelihood = JsonNumber(j, "log_marginal_likelihood", where);
  s->objective = JsonNumber(j, "objective", where);
  s->termination_type = JsonString(j, "termination_type", where);
  s->message = JsonString(j, "message", where);
  s->brief_report = JsonString(j, "brief_report", where);
  s->starts = JsonInt(j, "starts", where);
  s->restarts = JsonInt(j, "restarts", where);
  s->successful_starts = JsonInt(j, "successful_starts", where);
  s->best_start = JsonInt(j, "best_start", where);
  s->iterations = JsonInt(j, "iterations", where);
  s->gradient_check_error = JsonNumber(j, "gradient_check_error", where);
  s->loo_rmse = JsonNumber(j, "loo_rmse", where);
  s->loo_mean_squared_z = JsonNumber(j, "loo_mean_squared_z", where);
}

constexpr const char* kFormat = "gaitlab.gaussian_process";
constexpr int kVersion = 1;

}  // namespace

// ---------------------------------------------------------------------------------------------
bool GpOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (restarts < 0) return fail("restarts must be >= 0 (got " + std::to_string(restarts) + ")");
  if (max_iterations < 1) {
    return fail("max_iterations must be >= 1 (got " + std::to_string(max_iterations) + ")");
  }
  if (!non_negative(function_tolerance)) return fail("function_tolerance must be >= 0 (got " + FormatNumber(function_tolerance) + ")");
  if (!non_negative(gradient_tolerance)) return fail("gradient_tolerance must be >= 0 (got " + FormatNumber(gradient_tolerance) + ")");
  if (!non_negative(parameter_tolerance)) return fail("parameter_tolerance must be >= 0 (got " + FormatNumber(parameter_tolerance) + ")");
  if (!positive(prior_length_scale_fraction)) {
    return fail("prior_length_scale_fraction must be > 0 (got " + FormatNumber(prior_length_scale_fraction) + ")");
  }
  if (!positive(prior_log_length_scale_sd)) {
    return fail("prior_log_length_scale_sd must be > 0 (got " + FormatNumber(prior_log_length_scale_sd) + ")");
  }
  if (!positive(prior_signal_variance)) {
    return fail("prior_signal_variance must be > 0 (got " + FormatNumber(prior_signal_variance) + ")");
  }
  if (!positive(prior_log_signal_variance_sd)) {
    return fail("prior_log_signal_variance_sd must be > 0 (got " + FormatNumber(prior_log_signal_variance_sd) + ")");
  }
  if (!positive(prior_noise_variance)) {
    return fail("prior_noise_variance must be > 0 (got " + FormatNumber(prior_noise_variance) + ")");
  }
  if (!positive(prior_log_noise_variance_sd)) {
    return fail("prior_log_noise_variance_sd must be > 0 (got " + FormatNumber(prior_log_noise_variance_sd) + ")");
  }
  if (!positive(restart_spread)) return fail("restart_spread must be > 0 (got " + FormatNumber(restart_spread) + ")");
  if (!non_negative(noise_variance_floor)) {
    return fail("noise_variance_floor must be >= 0 (got " + FormatNumber(noise_variance_floor) + ")");
  }
  if (!positive(gradient_check_step) || gradient_check_step > 0.1) {
    return fail("gradient_check_step must be in (0, 0.1] (got " + FormatNumber(gradient_check_step) + ")");
  }
  return true;
}

Eigen::Vector3d GpHyperparameters::ToLog() const {
  return Eigen::Vector3d(std::log(length_scale), std::log(signal_variance), std::log(noise_variance));
}

GpHyperparameters GpHyperparameters::FromLog(const Eigen::Vector3d& t) {
  GpHyperparameters h;
  h.length_scale = std::exp(t[0]);
  h.signal_variance = std::exp(t[1]);
  h.noise_variance = std::exp(t[2]);
  return h;
}

void ValidateGpData(const GpData& data) {
  const size_t n = data.inputs.size();
  Require(n >= 2, "GP: needs at least 2 training inputs (speeds), got " + std::to_string(n));
  Require(data.targets.size() == n, "GP: " + std::to_string(n) + " training inputs but " +
                                        std::to_string(data.targets.size()) + " target rows");
  for (size_t i = 0; i < n; ++i) {
    Require(std::isfinite(data.inputs[i]),
            "GP: training input " + std::to_string(i) + " is not finite (" + FormatNumber(data.inputs[i]) + ")");
  }
  const size_t D = data.targets[0].size();
  Require(D >= 1, "GP: target row 0 (input " + FormatNumber(data.inputs[0]) + ") is empty");
  for (size_t i = 1; i < n; ++i) {
    Require(data.targets[i].size() == D,
            "GP: target row " + std::to_string(i) + " (input " + FormatNumber(data.inputs[i]) + ") has " +
                std::to_string(data.targets[i].size()) + " values, row 0 has " + std::to_string(D));
  }
  Require(data.output_names.empty() || data.output_names.size() == D,
          "GP: " + std::to_string(data.output_names.size()) + " output names for " +
              std::to_string(D) + " outputs");
  for (size_t i = 0; i < n; ++i) {
    for (size_t d = 0; d < D; ++d) {
      Require(std::isfinite(data.targets[i][d]),
              "GP: target " + OutputLabel(data.output_names, d) + " at input " + FormatNumber(data.inputs[i]) +
                  " (row " + std::to_string(i) + ") is not finite (" + FormatNumber(data.targets[i][d]) + ")");
    }
  }
  // Inputs within the tolerance of each other are replicates of one input (several policies
  // learned at one speed); at least two distinct inputs are needed to say anything about a trend.
  Require(InputBlocks(data.inputs).size() >= 2,
          "GP: every training input is the same (" + FormatNumber(data.inputs[0]) +
              "); needs at least 2 distinct inputs (speeds)");
}

std::vector<std::vector<Eigen::Index>> InputBlocks(const std::vector<double>& inputs) {
  std::vector<Eigen::Index> order(inputs.size());
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return inputs[static_cast<size_t>(a)] < inputs[static_cast<size_t>(b)];
  });
  std::vector<std::vector<Eigen::Index>> blocks;
  double first = 0.0;
  for (Eigen::Index i : order) {
    const double v = inputs[static_cast<size_t>(i)];
    if (blocks.empty() || v - first > kDuplicateTolerance * std::max(1.0, std::abs(v))) {
      blocks.push_back({});
      first = v;
    }
    blocks.back().push_back(i);
  }
  return blocks;
}

void LeaveBlocksOut(const Eigen::MatrixXd& K_inv, const Eigen::VectorXd& alpha,
                    const std::vector<std::vector<Eigen::Index>>& blocks, Eigen::VectorXd* residual,
                    Eigen::VectorXd* variance) {
  residual->setZero(alpha.size());
  variance->setZero(alpha.size());
  for (const auto& block : blocks) {
    const Eigen::Index m = static_cast<Eigen::Index>(block.size());
    Eigen::MatrixXd P(m, m);
    Eigen::VectorXd a(m);
    for (Eigen::Index r = 0; r < m; ++r) {
      a[r] = alpha[block[r]];
      for (Eigen::Index c = 0; c < m; ++c) P(r, c) = K_inv(block[r], block[c]);
    }
    // y_I - mu_{-I} = P_II^-1 alpha_I and Cov_{-I} = P_II^-1 (the conditional of the held-out block).
    const Eigen::LLT<Eigen::MatrixXd> llt(P);
    const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(m, m));
    const Eigen::VectorXd res = cov * a;
    for (Eigen::Index r = 0; r < m; ++r) {
      (*residual)[block[r]] = res[r];
      (*variance)[block[r]] = cov(r, r);
    }
  }
}

bool GpLogMarginalLikelihood(const Eigen::VectorXd& x, const Eigen::MatrixXd& Y,
                             const Eigen::Vector3d& log_hyper, double noise_floor, double* lml,
                             Eigen::Vector3d* gradient) {
  const Eigen::Index n = x.size();
  Require(n >= 1 && Y.rows() == n && Y.cols() >= 1,
          "GpLogMarginalLikelihood: Y must be " + std::to_string(n) + " x D with D >= 1, got " +
              std::to_string(Y.rows()) + " x " + std::to_string(Y.cols()));
  const double l = std::exp(log_hyper[0]);
  const double sf2 = std::exp(log_hyper[1]);
  const double sn2 = std::exp(log_hyper[2]);
  if (!(std::isfinite(l) && l > 0.0 && std::isfinite(sf2) && std::isfinite(sn2))) return false;

  Eigen::MatrixXd D2, Kf;
  KernelMatrices(x, l, sf2, &D2, &Kf);
  Eigen::MatrixXd K = Kf;
  K.diagonal().array() += sn2 + noise_floor;
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd diag_L = llt.matrixLLT().diagonal();
  if (!(diag_L.array() > 0.0).all()) return false;

  const double num_outputs = static_cast<double>(Y.cols());
  const Eigen::MatrixXd A = llt.solve(Y);  // n x D: K^-1 y_d
  const double half_log_det = diag_L.array().log().sum();
  *lml = -0.5 * (Y.array() * A.array()).sum() - num_outputs * half_log_det -
         0.5 * static_cast<double>(n) * num_outputs * kLog2Pi;
  if (!std::isfinite(*lml)) return false;

  if (gradient) {
    // W = sum_d a_d a_d^T - D K^-1;  d lml / d theta_j = 1/2 sum_ij W_ij (dK/dtheta_j)_ij.
    const Eigen::MatrixXd W =
        A * A.transpose() - num_outputs * llt.solve(Eigen::MatrixXd::Identity(n, n));
    (*gradient)[0] = 0.5 * (W.array() * Kf.array() * D2.array()).sum() / (l * l);  // dK/dlog l
    (*gradient)[1] = 0.5 * (W.array() * Kf.array()).sum();                           // dK/dlog sf2 = Kf
    (*gradient)[2] = 0.5 * sn2 * W.trace();                                          // dK/dlog sn2 = sn2 I
    if (!gradient->allFinite()) return false;
  }
  return true;
}

GpGradientCheck CheckGpGradient(const Eigen::VectorXd& x, const Eigen::MatrixXd& Y,
                                const Eigen::Vector3d& log_hyper, double noise_floor, double step) {
  Require(std::isfinite(step) && step > 0.0, "CheckGpGradient: step must be > 0 (got " + FormatNumber(step) + ")");
  GpGradientCheck c;
  double f = 0.0;
  c.ok = GpLogMarginalLikelihood(x, Y, log_hyper, noise_floor, &f, &c.analytic);
  // Fourth-order central stencil: the LML carries roundoff of ~1e-10 (K is ill-conditioned when
  // the noise is small) and large third derivatives in log sn2, so the two-point formula cannot
  // get below ~1e-6 at any step; this one reaches ~1e-8 at step 1e-3.
  for (int j = 0; j < 3 && c.ok; ++j) {
    double f_at[4] = {0.0, 0.0, 0.0, 0.0};
    const double offsets[4] = {-2.0 * step, -step, step, 2.0 * step};
    for (int k = 0; k < 4 && c.ok; ++k) {
      Eigen::Vector3d t = log_hyper;
      t[j] += offsets[k];
      c.ok = GpLogMarginalLikelihood(x, Y, t, noise_floor, &f_at[k], nullptr);
    }
    c.numeric[j] = (f_at[0] - 8.0 * f_at[1] + 8.0 * f_at[2] - f_at[3]) / (12.0 * step);
  }
  if (!c.ok) {
    c.error = std::numeric_limits<double>::infinity();
    return c;
  }
  c.error = (c.analytic - c.numeric).cwiseAbs().maxCoeff() /
            std::max(1.0, c.analytic.cwiseAbs().maxCoeff());
  return c;
}

// ---------------------------------------------------------------------------------------------
GaussianProcess GaussianProcess::Build(const GpData& data, const GpOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error("invalid GpOptions: " + why);
  ValidateGpData(data);
  const Eigen::Index n = static_cast<Eigen::Index>(data.inputs.size());
  const Eigen::Index D = static_cast<Eigen::Index>(data.targets[0].size());

  GaussianProcess gp;
  gp.options_ = options;
  gp.names_ = data.output_names;
  if (gp.names_.empty()) {
    for (Eigen::Index d = 0; d < D; ++d) gp.names_.push_back("output_" + std::to_string(d));
  }
  gp.inputs_ = Eigen::Map<const Eigen::VectorXd>(data.inputs.data(), n);
  gp.targets_.resize(n, D);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index d = 0; d < D; ++d) gp.targets_(i, d) = data.targets[i][d];
  }
  gp.mean_.resize(D);
  gp.scale_.resize(D);
  gp.constant_.assign(D, false);
  for (Eigen::Index d = 0; d < D; ++d) {
    const double mean = gp.targets_.col(d).mean();
    const double sd = std::sqrt((gp.targets_.col(d).array() - mean).square().mean());
    gp.mean_[d] = mean;
    gp.constant_[d] = sd == 0.0 || sd <= kConstantTolerance * std::abs(mean);
    gp.scale_[d] = gp.constant_[d] ? 1.0 : sd;
  }
  gp.hyper_.assign(D, GpHyperparameters{});
  gp.summaries_.assign(D, GpFitSummary{});
  for (Eigen::Index d = 0; d < D; ++d) gp.summaries_[d].output_name = gp.names_[d];
  gp.Standardise();
  return gp;
}

std::vector<std::vector<Eigen::Index>> GaussianProcess::HyperparameterGroups(bool shared) const {
  std::vector<std::vector<Eigen::Index>> groups;
  for (Eigen::Index d = 0; d < targets_.cols(); ++d) {
    if (constant_[d]) continue;
    if (shared && !groups.empty()) {
      groups.front().push_back(d);
    } else {
      groups.push_back({d});
    }
  }
  return groups;
}

double GaussianProcess::NegativeLogPosteriorOf(const std::vector<Eigen::Index>& group, const GpHyperparameters& h,
                                               const GpOptions& options) const {
  Eigen::MatrixXd Y(inputs_.size(), static_cast<Eigen::Index>(group.size()));
  for (size_t k = 0; k < group.size(); ++k) Y.col(static_cast<Eigen::Index>(k)) = standardised_.col(group[k]);
  const NegativeLogPosterior f(inputs_, Y, MakePrior(options, max_input() - min_input()), options.noise_variance_floor);
  const Eigen::Vector3d theta = h.ToLog();
  double value = std::numeric_limits<double>::infinity();
  if (!f.Evaluate(theta.data(), &value, nullptr)) return std::numeric_limits<double>::infinity();
  return value;
}

GaussianProcess GaussianProcess::Fit(const GpData& data, const GpOptions& options) {
  GaussianProcess gp = Build(data, options);
  const Eigen::Index D = gp.targets_.cols();
  const LogPrior prior = MakePrior(options, gp.max_input() - gp.min_input());
  const std::vector<Eigen::Vector3d> starts = StartingPoints(options, prior);

  const std::vector<std::vector<Eigen::Index>> groups = gp.HyperparameterGroups(options.shared_hyperparameters);

  ceres::GradientProblemSolver::Options solver;
  solver.line_search_direction_type = ceres::LBFGS;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;

  for (const auto& group : groups) {
    Eigen::MatrixXd Y(gp.inputs_.size(), static_cast<Eigen::Index>(group.size()));
    for (size_t k = 0; k < group.size(); ++k) Y.col(static_cast<Eigen::Index>(k)) = gp.standardised_.col(group[k]);
    ceres::GradientProblem problem(
        new NegativeLogPosterior(gp.inputs_, Y, prior, options.noise_variance_floor));

    Eigen::Vector3d best_theta = prior.mu;
    double best_objective = std::numeric_limits<double>::infinity();
    int best_start = -1, successful = 0;
    ceres::GradientProblemSolver::Summary best_summary, first_summary;
    for (size_t s = 0; s < starts.size(); ++s) {
      double p[3] = {starts[s][0], starts[s][1], starts[s][2]};
      ceres::GradientProblemSolver::Summary summary;
      ceres::Solve(solver, problem, p, &summary);
      if (s == 0) first_summary = summary;
      double value = 0.0;
      if (summary.termination_type == ceres::FAILURE || !problem.Evaluate(p, &value, nullptr)) continue;
      ++successful;
      if (value < best_objective) {
        best_objective = value;
        best_theta = Eigen::Vector3d(p[0], p[1], p[2]);
        best_start = static_cast<int>(s);
        best_summary = summary;
      }
    }
    if (best_start < 0) {  // every start failed: fall back to the prior medians, say so
      best_summary = first_summary;
      double value = std::numeric_limits<double>::infinity();
      const double p[3] = {prior.mu[0], prior.mu[1], prior.mu[2]};
      if (problem.Evaluate(p, &value, nullptr)) best_objective = value;
    }
    const GpGradientCheck check = CheckGpGradient(gp.inputs_, Y, best_theta, options.noise_variance_floor,
                                                  options.gradient_check_step);
    const GpHyperparameters h = GpHyperparameters::FromLog(best_theta);
    for (Eigen::Index d : group) {
      gp.hyper_[d] = h;
      GpFitSummary& s = gp.summaries_[d];
      s.fitted = true;
      s.objective = best_objective;
      s.termination_type = ceres::TerminationTypeToString(best_summary.termination_type);
      s.message = best_summary.message;
      s.brief_report = best_summary.BriefReport();
      s.starts = static_cast<int>(starts.size());
      s.restarts = options.restarts;
      s.successful_starts = successful;
      s.best_start = best_start;
      s.iterations = std::max(0, static_cast<int>(best_summary.iterations.size()) - 1);
      s.gradient_check_error = check.error;
    }
  }
  for (Eigen::Index d = 0; d < D; ++d) {
    if (!gp.constant_[d]) continue;
    gp.hyper_[d] = GpHyperparameters::FromLog(prior.mu);
    gp.summaries_[d].constant_target = true;
    gp.summaries_[d].termination_type = "NOT_FITTED";
    gp.summaries_[d].message = "target is constant over the inputs: predicted exactly, variance 0";
  }
  gp.Factorise();
  gp.ComputeLooSummaries();
  return gp;
}

GaussianProcess GaussianProcess::WithHyperparameters(const GpData& data,
                                                     const std::vector<GpHyperparameters>& hyperparameters,
                                                     const GpOptions& options) {
  GaussianProcess gp = Build(data, options);
  const size_t D = static_cast<size_t>(gp.targets_.cols());
  Require(hyperparameters.size() == 1 || hyperparameters.size() == D,
          "GP: " + std::to_string(hyperparameters.size()) + " hyperparameter sets for " +
              std::to_string(D) + " outputs (give 1 or " + std::to_string(D) + ")");
  for (size_t d = 0; d < D; ++d) {
    const GpHyperparameters& h = hyperparameters[hyperparameters.size() == 1 ? 0 : d];
    Require(std::isfinite(h.length_scale) && h.length_scale > 0 && std::isfinite(h.signal_variance) &&
                h.signal_variance > 0 && std::isfinite(h.noise_variance) && h.noise_variance >= 0,
            "GP: hyperparameters of " + OutputLabel(gp.names_, d) +
                ": length_scale and signal_variance must be > 0 and noise_variance >= 0, got (" +
                FormatNumber(h.length_scale) + ", " + FormatNumber(h.signal_variance) + ", " + FormatNumber(h.noise_variance) + ")");
    gp.hyper_[d] = h;
    GpFitSummary& s = gp.summaries_[d];
    s.constant_target = gp.constant_[d];
    s.termination_type = "NOT_FITTED";
    s.message = gp.constant_[d] ? "target is constant over the inputs: predicted exactly, variance 0"
                                : "hyperparameters given, not fitted";
  }
  gp.Factorise();
  // The objective means what it means after Fit: the negative log posterior of the group's
  // hyperparameters (one group of all outputs when they share one set, as Fit would fit them).
  bool all_equal = true;
  for (const GpHyperparameters& h : hyperparameters)
    all_equal = all_equal && h.length_scale == hyperparameters[0].length_scale &&
                h.signal_variance == hyperparameters[0].signal_variance &&
                h.noise_variance == hyperparameters[0].noise_variance;
  for (const auto& group : gp.HyperparameterGroups(options.shared_hyperparameters && all_equal)) {
    const double objective = gp.NegativeLogPosteriorOf(group, gp.hyper_[static_cast<size_t>(group[0])], options);
    for (Eigen::Index d : group) gp.summaries_[static_cast<size_t>(d)].objective = objective;
  }
  for (size_t d = 0; d < D; ++d) {
    GpFitSummary& s = gp.summaries_[d];
    const GpHyperparameters& h = gp.hyper_[d];
    if (!gp.constant_[d] && h.noise_variance > 0) {
      s.gradient_check_error =
          CheckGpGradient(gp.inputs_, gp.standardised_.col(static_cast<Eigen::Index>(d)), h.ToLog(),
                          options.noise_variance_floor, options.gradient_check_step)
              .error;
    }
  }
  gp.ComputeLooSummaries();
  return gp;
}

void GaussianProcess::Standardise() {
  standardised_.resize(targets_.rows(), targets_.cols());
  for (Eigen::Index d = 0; d < targets_.cols(); ++d) {
    if (constant_[d]) {
      standardised_.col(d).setZero();
    } else {
      standardised_.col(d) = (targets_.col(d).array() - mean_[d]) / scale_[d];
    }
  }
}

void GaussianProcess::Factorise() {
  const Eigen::Index n = inputs_.size(), D = targets_.cols();
  chol_.assign(D, Eigen::MatrixXd());
  alpha_ = Eigen::MatrixXd::Zero(n, D);
  for (Eigen::Index d = 0; d < D; ++d) {
    summaries_[d].hyperparameters = hyper_[d];
    if (constant_[d]) continue;
    const GpHyperparameters& h = hyper_[d];
    Eigen::MatrixXd D2, K;
    KernelMatrices(inputs_, h.length_scale, h.signal_variance, &D2, &K);
    K.diagonal().array() += h.noise_variance + options_.noise_variance_floor;
    const Eigen::LLT<Eigen::MatrixXd> llt(K);
    Require(llt.info() == Eigen::Success && (llt.matrixLLT().diagonal().array() > 0.0).all(),
            "GP: kernel matrix of " + OutputLabel(names_, static_cast<size_t>(d)) +
                " is not positive definite at length_scale " + FormatNumber(h.length_scale) +
                ", signal_variance " + FormatNumber(h.signal_variance) + ", noise_variance " +
                FormatNumber(h.noise_variance) + "; raise noise_variance_floor");
    chol_[d] = llt.matrixL();
    alpha_.col(d) = llt.solve(standardised_.col(d));
    summaries_[d].log_marginal_likelihood =
        -0.5 * standardised_.col(d).dot(alpha_.col(d)) -
        chol_[d].diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * kLog2Pi;
  }
}

void GaussianProcess::ComputeLooSummaries() {
  const GpLooResult loo = LeaveOneOut();
  for (Eigen::Index d = 0; d < targets_.cols(); ++d) {
    summaries_[d].loo_rmse = loo.rmse[d];
    summaries_[d].loo_mean_squared_z = loo.mean_squared_z[d];
  }
}

void GaussianProcess::RequireModel(const char* what) const {
  Require(!empty(), std::string("GaussianProcess::") + what + ": the model is empty (not fitted or loaded)");
}

const GpHyperparameters& GaussianProcess::hyperparameters(int output) const {
  RequireModel("hyperparameters");
  Require(output >= 0 && output < num_outputs(),
          "GaussianProcess::hyperparameters: output " + std::to_string(output) + " out of range [0, " +
              std::to_string(num_outputs()) + ")");
  return hyper_[static_cast<size_t>(output)];
}

GpPrediction GaussianProcess::Predict(double input, bool include_noise) const {
  RequireModel("Predict");
  Require(std::isfinite(input), "GP: prediction input is not finite (" + FormatNumber(input) + ")");
  const Eigen::Index D = targets_.cols();
  GpPrediction out;
  out.mean.resize(D);
  out.variance.resize(D);
  for (Eigen::Index d = 0; d < D; ++d) {
    if (constant_[d]) {
      out.mean[d] = mean_[d];
      out.variance[d] = 0.0;
      continue;
    }
    const GpHyperparameters& h = hyper_[d];
    const Eigen::VectorXd k = KernelVector(inputs_, input, h);
    const Eigen::VectorXd v = chol_[d].triangularView<Eigen::Lower>().solve(k);
    double var = std::max(0.0, h.signal_variance - v.squaredNorm());
    if (include_noise) var += h.noise_variance + options_.noise_variance_floor;
    out.mean[d] = mean_[d] + scale_[d] * k.dot(alpha_.col(d));
    out.variance[d] = scale_[d] * scale_[d] * var;
  }
  return out;
}

Json GaussianProcess::RuntimeOutput(int d) const {
  RequireModel("RuntimeOutput");
  const size_t j = static_cast<size_t>(d);
  if (constant_[j]) return Json{{"kind", "constant"}, {"mean", mean_[d]}, {"scale", scale_[d]}};
  const GpHyperparameters& h = hyper_[j];
  const Eigen::MatrixXd& L = chol_[j];
  return Json{{"kind", "gp"},
              {"mean", mean_[d]},
              {"scale", scale_[d]},
              {"length_scale", h.length_scale},
              {"signal_variance", h.signal_variance},
              {"noise", h.noise_variance + options_.noise_variance_floor},
              {"alpha", std::vector<double>(alpha_.col(d).data(), alpha_.col(d).data() + alpha_.rows())},
              {"chol", std::vector<double>(L.data(), L.data() + L.size())}};
}

GpLooResult GaussianProcess::LeaveOneOut(bool reestimate_mean) const {
  RequireModel("LeaveOneOut");
  const Eigen::Index n = inputs_.size(), D = targets_.cols();
  const std::vector<std::vector<Eigen::Index>> blocks =
      InputBlocks(std::vector<double>(inputs_.data(), inputs_.data() + n));
  GpLooResult r;
  r.mean = targets_;
  r.variance = Eigen::MatrixXd::Zero(n, D);
  r.residual = Eigen::MatrixXd::Zero(n, D);
  r.rmse = Eigen::VectorXd::Zero(D);
  r.mean_squared_z = Eigen::VectorXd::Zero(D);
  for (Eigen::Index d = 0; d < D; ++d) {
    if (constant_[d]) continue;
    Eigen::VectorXd residual_std, variance_std;
    if (reestimate_mean) {
      const GpHyperparameters& h = hyper_[d];
      Eigen::MatrixXd D2, K;
      KernelMatrices(inputs_, h.length_scale, h.signal_variance, &D2, &K);
      K.diagonal().array() += h.noise_variance + options_.noise_variance_floor;
      ConditionOnOtherBlocks(K, standardised_.col(d), blocks, &residual_std, &variance_std);
    } else {
      // K^-1 from the factor: K^-1 = L^-T L^-1.
      const Eigen::MatrixXd L_inv =
          chol_[d].triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
      LeaveBlocksOut(L_inv.transpose() * L_inv, alpha_.col(d), blocks, &residual_std, &variance_std);
    }
    r.residual.col(d) = scale_[d] * residual_std;
    r.mean.col(d) = targets_.col(d) - r.residual.col(d);
    r.variance.col(d) = scale_[d] * scale_[d] * variance_std;
    r.rmse[d] = std::sqrt(r.residual.col(d).squaredNorm() / static_cast<double>(n));
    r.mean_squared_z[d] = (residual_std.array().square() / variance_std.array()).mean();
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
Json GaussianProcess::ToJson() const {
  RequireModel("ToJson");
  Json outputs = Json::array();
  for (Eigen::Index d = 0; d < targets_.cols(); ++d) {
    std::vector<double> t(targets_.col(d).data(), targets_.col(d).data() + targets_.rows());
    outputs.push_back(Json{{"name", names_[d]},
                           {"targets", t},
                           {"mean", mean_[d]},
                           {"scale", scale_[d]},
                           {"constant", static_cast<bool>(constant_[d])},
                           {"hyperparameters", HyperToJson(hyper_[d])},
                           {"summary", SummaryToJson(summaries_[d])}});
  }
  return Json{{"format", kFormat},
              {"version", kVersion},
              {"options", gaitlab::ToJson(options_)},
              {"inputs", std::vector<double>(inputs_.data(), inputs_.data() + inputs_.size())},
              {"outputs", outputs}};
}

GaussianProcess GaussianProcess::FromJson(const Json& j, const std::string& source) {
  try {
    Require(j.is_object(), "a GP model must be a JSON object");
    Require(JsonString(j, "format", "model") == kFormat,
            "model.format is not '" + std::string(kFormat) + "'");
    const int version = JsonInt(j, "version", "model");
    Require(version == kVersion, "model.version " + std::to_string(version) + " is not supported (expected " +
                                     std::to_string(kVersion) + ")");
    GpOptions options;
    try {
      gaitlab::FromJson(JsonField(j, "options", "model"), "options", &options);
    } catch (const Error&) {
      // FromJson has read the values before validating them: name the bad field here too.
      std::string why;
      if (!options.IsValid(&why)) throw Error("model.options: invalid GpOptions: " + why);
      throw;
    }

    GpData data;
    data.inputs = JsonNumbers(j, "inputs", "model", kGpMaxInputs);
    const Json& outputs = JsonField(j, "outputs", "model");
    Require(outputs.is_array() && !outputs.empty(), "model.outputs must be a non-empty list");
    Require(outputs.size() <= kGpMaxOutputs, "model.outputs lists " + std::to_string(outputs.size()) +
                                                 " outputs, at most " + std::to_string(kGpMaxOutputs) + " allowed");
    const size_t n = data.inputs.size(), D = outputs.size();
    data.targets.assign(n, std::vector<double>(D));
    for (size_t d = 0; d < D; ++d) {
      const std::string where = "model.outputs[" + std::to_string(d) + "]";
      data.output_names.push_back(JsonString(outputs[d], "name", where));
      const std::vector<double> t = JsonNumbers(outputs[d], "targets", where);
      Require(t.size() == n, where + ".targets has " + std::to_string(t.size()) + " values for " +
                                 std::to_string(n) + " inputs");
      for (size_t i = 0; i < n; ++i) data.targets[i][d] = t[i];
    }
    GaussianProcess gp = Build(data, options);  // validates data and options
    for (size_t d = 0; d < D; ++d) {
      const std::string where = "model.outputs[" + std::to_string(d) + "]";
      const Json& o = outputs[d];
      gp.mean_[d] = JsonNumber(o, "mean", where);
      gp.scale_[d] = JsonNumber(o, "scale", where);
      Require(gp.scale_[d] > 0, where + ".scale must be > 0");
      gp.constant_[d] = JsonBool(o, "constant", where);
      gp.hyper_[d] = HyperFromJson(JsonField(o, "hyperparameters", where), where + ".hyperparameters");
      SummaryFromJson(JsonField(o, "summary", where), where + ".summary", &gp.summaries_[d]);
    }
    const std::vector<GpFitSummary> saved = gp.summaries_;
    gp.Standardise();
    gp.Factorise();
    gp.summaries_ = saved;  // the record of the fit, as written
    for (size_t d = 0; d < D; ++d) gp.summaries_[d].hyperparameters = gp.hyper_[d];
    return gp;
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": " + e.what());
  }
}

void GaussianProcess::Save(const std::string& path) const {
  WriteFileAtomic(path, ToJson().dump(1) + "\n");
}

GaussianProcess GaussianProcess::Load(const std::string& path) {
  const std::string text = ReadFile(path);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
  return FromJson(j, path);
}

}  // namespace gaitlab
