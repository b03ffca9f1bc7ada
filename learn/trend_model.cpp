// Constant and linear speed models (Bayesian polynomial regression), fit, prediction, leave-one-out.
#include "learn/trend_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lib/format.h"
#include "lib/error.h"

namespace gaitlab {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
constexpr double kMinLogNoise = -18.420680743952367;  // log 1e-8
constexpr double kMaxLogNoise = 4.605170185988092;    // log 1e2

// log N(y; 0, Phi Phi^T + s I) and, if asked, K^-1 and K^-1 y.
bool LogLikelihood(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y, double s, double* lml,
                   Eigen::MatrixXd* K_inv = nullptr, Eigen::VectorXd* alpha = nullptr) {
  const Eigen::Index n = y.size();
  Eigen::MatrixXd K = Phi * Phi.transpose();
  K.diagonal().array() += s;
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd a = llt.solve(y);
  *lml = -0.5 * y.dot(a) - llt.matrixLLT().diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * kLog2Pi;
  if (K_inv) *K_inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  if (alpha) *alpha = a;
  return std::isfinite(*lml);
}

}  // namespace

PolynomialSpeedModel PolynomialSpeedModel::Build(const GaussianProcess& data, int degree) {
  Require(degree == 0 || degree == 1, "PolynomialSpeedModel: degree must be 0 or 1 (got " + std::to_string(degree) + ")");
  Require(!data.empty(), "PolynomialSpeedModel: the data model is empty");
  PolynomialSpeedModel m;
  m.degree_ = degree;
  m.floor_ = data.options().noise_variance_floor;
  m.inputs_ = data.inputs();
  m.y_ = data.standardised_targets();
  m.mean_ = data.target_mean();
  m.scale_ = data.target_scale();
  const Eigen::Index D = m.y_.cols();
  for (Eigen::Index d = 0; d < D; ++d) m.constant_.push_back(data.constant_output(static_cast<int>(d)));
  const double lo = m.inputs_.minCoeff(), hi = m.inputs_.maxCoeff();
  m.centre_ = 0.5 * (lo + hi);
  m.half_span_ = std::max(0.5 * (hi - lo), 1e-12);
  return m;
}

Eigen::VectorXd PolynomialSpeedModel::Basis(double input) const {
  Eigen::VectorXd phi(degree_ + 1);
  phi[0] = 1.0;
  if (degree_ == 1) phi[1] = (input - centre_) / half_span_;
  return phi;
}

Eigen::MatrixXd PolynomialSpeedModel::Design() const {
  Eigen::MatrixXd Phi(inputs_.size(), degree_ + 1);
  for (Eigen::Index i = 0; i < inputs_.size(); ++i) Phi.row(i) = Basis(inputs_[i]).transpose();
  return Phi;
}

PolynomialSpeedModel PolynomialSpeedModel::Fit(const GaussianProcess& data, int degree) {
  PolynomialSpeedModel m = Build(data, degree);
  const Eigen::MatrixXd Phi = m.Design();
  m.noise_.assign(static_cast<size_t>(m.y_.cols()), 0.0);
  for (Eigen::Index d = 0; d < m.y_.cols(); ++d) {
    if (m.constant_[static_cast<size_t>(d)]) continue;
    const Eigen::VectorXd y = m.y_.col(d);
    auto f = [&](double log_s) {
      double lml = -std::numeric_limits<double>::infinity();
      if (!LogLikelihood(Phi, y, std::exp(log_s) + m.floor_, &lml)) return -std::numeric_limits<double>::infinity();
      return lml;
    };
    // The likelihood in log sn2 is unimodal for a fixed basis (one variance component besides the
    // prior's): golden section to 1e-10 in log units.
    double a = kMinLogNoise, b = kMaxLogNoise;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = f(x1), f2 = f(x2);
    while (b - a > 1e-10) {
      if (f1 < f2) {
        a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = f(x2);
      } else {
        b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = f(x1);
      }
    }
    m.noise_[static_cast<size_t>(d)] = std::exp(0.5 * (a + b));
  }
  m.Factorise();
  return m;
}

PolynomialSpeedModel PolynomialSpeedModel::WithNoise(const GaussianProcess& data, int degree,
                                                     const std::vector<double>& noise_variance) {
  PolynomialSpeedModel m = Build(data, degree);
  Require(noise_variance.size() == static_cast<size_t>(m.y_.cols()),
          "PolynomialSpeedModel: " + std::to_string(noise_variance.size()) + " noise variances for " +
              std::to_string(m.y_.cols()) + " outputs");
  for (double s : noise_variance) {
    Require(std::isfinite(s) && s >= 0, "PolynomialSpeedModel: noise variance must be finite and >= 0 (got " +
                                            FormatNumber(s) + ")");
  }
  m.noise_ = noise_variance;
  m.Factorise();
  return m;
}

void PolynomialSpeedModel::Factorise() {
  const Eigen::Index n = inputs_.size(), D = y_.cols();
  design_ = Design();
  const Eigen::MatrixXd& Phi = design_;
  K_inv_.assign(static_cast<size_t>(D), Eigen::MatrixXd());
  alpha_ = Eigen::MatrixXd::Zero(n, D);
  lml_.assign(static_cast<size_t>(D), 0.0);
  for (Eigen::Index d = 0; d < D; ++d) {
    const size_t k = static_cast<size_t>(d);
    if (constant_[k]) continue;
    Eigen::VectorXd a;
    const bool ok = LogLikelihood(Phi, y_.col(d), noise_[k] + floor_, &lml_[k], &K_inv_[k], &a);
    Require(ok, "PolynomialSpeedModel: the kernel matrix of output " + std::to_string(d) +
                    " is not positive definite; raise noise_variance_floor");
    alpha_.col(d) = a;
  }
}

GpPrediction PolynomialSpeedModel::Predict(double input, bool include_noise) const {
  Require(!empty(), "PolynomialSpeedModel::Predict on an empty model");
  Require(std::isfinite(input), "PolynomialSpeedModel: prediction input is not finite (" + FormatNumber(input) + ")");
  const Eigen::Index D = y_.cols();
  const Eigen::VectorXd phi = Basis(input);
  const Eigen::VectorXd k = design_ * phi;  // n: k(v_i, input)
  GpPrediction out;
  out.mean.resize(D);
  out.variance.resize(D);
  for (Eigen::Index d = 0; d < D; ++d) {
    const size_t j = static_cast<size_t>(d);
    if (constant_[j]) {
      out.mean[d] = mean_[d];
      out.variance[d] = 0.0;
      continue;
    }
    double var = std::max(0.0, phi.squaredNorm() - k.dot(K_inv_[j] * k));
    if (include_noise) var += noise_[j] + floor_;
    out.mean[d] = mean_[d] + scale_[d] * k.dot(alpha_.col(d));
    out.variance[d] = scale_[d] * scale_[d] * var;
  }
  return out;
}

Json PolynomialSpeedModel::RuntimeOutput(int d) const {
  Require(!empty(), "PolynomialSpeedModel::RuntimeOutput on an empty model");
  const size_t j = static_cast<size_t>(d);
  if (constant_[j]) return Json{{"kind", "constant"}, {"mean", mean_[d]}, {"scale", scale_[d]}};
  return Json{{"kind", "poly"},
              {"mean", mean_[d]},
              {"scale", scale_[d]},
              {"degree", degree_},
              {"centre", centre_},
              {"half_span", half_span_},
              {"design", std::vector<double>(design_.data(), design_.data() + design_.size())},
              {"k_inv", std::vector<double>(K_inv_[j].data(), K_inv_[j].data() + K_inv_[j].size())},
              {"alpha", std::vector<double>(alpha_.col(d).data(), alpha_.col(d).data() + alpha_.rows())},
              {"noise", noise_[j] + floor_}};
}

GpLooResult PolynomialSpeedModel::LeaveOneOut() const {
  Require(!empty(), "PolynomialSpeedModel::LeaveOneOut on an empty model");
  const Eigen::Index n = inputs_.size(), D = y_.cols();
  const std::vector<std::vector<Eigen::Index>> blocks =
      InputBlocks(std::vector<double>(inputs_.data(), inputs_.data() + n));
  GpLooResult r;
  r.mean = Eigen::MatrixXd::Zero(n, D);
  r.variance = Eigen::MatrixXd::Zero(n, D);
  r.residual = Eigen::MatrixXd::Zero(n, D);
  r.rmse = Eigen::VectorXd::Zero(D);
  r.mean_squared_z = Eigen::VectorXd::Zero(D);
  for (Eigen::Index d = 0; d < D; ++d) {
    const size_t j = static_cast<size_t>(d);
    const Eigen::VectorXd target = mean_[d] + scale_[d] * y_.col(d).array();
    if (constant_[j]) {
      r.mean.col(d) = target;
      continue;
    }
    Eigen::VectorXd res, var;
    LeaveBlocksOut(K_inv_[j], alpha_.col(d), blocks, &res, &var);
    r.residual.col(d) = scale_[d] * res;
    r.mean.col(d) = target - r.residual.col(d);
    r.variance.col(d) = scale_[d] * scale_[d] * var;
    r.rmse[d] = std::sqrt(r.residual.col(d).squaredNorm() / static_cast<double>(n));
    r.mean_squared_z[d] = (res.array().square() / var.array()).mean();
  }
  return r;
}

}  // namespace gaitlab
