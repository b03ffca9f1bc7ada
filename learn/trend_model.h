// Constant and linear speed models: Bayesian regression of each output of a parameter group on a
// polynomial in speed, the simple alternatives the speed model weighs against the GP.
//
// Model, per output d, on the GP's standardised targets y_d (same data, mean and scale):
//
//   y_d = Phi beta + e,  beta ~ N(0, I),  e ~ N(0, (sn2_d + noise_variance_floor) I),
//   Phi = [1]                    (degree 0: constant)
//   Phi = [1, (v - c) / w]       (degree 1: linear; c, w the centre and half-span of the speeds)
//
// i.e. a Gaussian process with the kernel k(v, v') = phi(v)^T phi(v'), so its marginal likelihood,
// leave-one-speed-out figures and predictive variances are comparable to the squared-exponential
// GP's on the same standardised data.  The unit prior on beta is weak for standardised targets
// (the data pin beta down after two or three speeds).  sn2_d maximises the marginal likelihood
// (golden section over log sn2 in [1e-8, 1e2]); it absorbs the learning noise and whatever the
// polynomial cannot follow, so the predictive sd of a model too simple for its data grows instead
// of staying overconfident, and the leave-one-speed-out error says which model to keep.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "learn/gp.h"

namespace gaitlab {

class PolynomialSpeedModel {
 public:
  PolynomialSpeedModel() = default;
  /// Fits degree 0 or 1 to every output of `data`'s training set (its inputs, standardised
  /// targets and standardisation); `data` must outlive nothing (the model copies what it needs).
  static PolynomialSpeedModel Fit(const GaussianProcess& data, int degree);
  /// The same with given noise variances (standardised units^2, one per output, >= 0): a saved model.
  static PolynomialSpeedModel WithNoise(const GaussianProcess& data, int degree,
                                        const std::vector<double>& noise_variance);

  int degree() const { return degree_; }
  bool empty() const { return inputs_.size() == 0; }
  /// Mean and variance of every output at `input`, original units: of the latent function, or of
  /// a new observation (noise included) with `include_noise`.
  GpPrediction Predict(double input, bool include_noise = false) const;
  /// What Predict needs for output d, for the gait-table runtime: {"kind": "poly" or
  /// "constant", "mean", "scale", "degree", "centre", "half_span", "design" (n x (degree + 1),
  /// column-major), "k_inv" (n x n), "alpha" (n), "noise" (noise variance + floor)}.
  Json RuntimeOutput(int d) const;
  /// Leave-one-input-out (each speed held out with its replicates), as GaussianProcess::LeaveOneOut.
  GpLooResult LeaveOneOut() const;
  const std::vector<double>& noise_variance() const { return noise_; }  ///< per output, standardised
  /// Per output: log p(y_d) at the fitted noise (standardised units; 0 for a constant output).
  const std::vector<double>& log_marginal_likelihood() const { return lml_; }

 private:
  static PolynomialSpeedModel Build(const GaussianProcess& data, int degree);
  Eigen::VectorXd Basis(double input) const;
  Eigen::MatrixXd Design() const;  // n x p
  void Factorise();

  int degree_{0};
  double floor_{0.0};
  double centre_{0.0}, half_span_{1.0};
  Eigen::VectorXd inputs_;
  Eigen::MatrixXd y_;             // n x D standardised
  Eigen::VectorXd mean_, scale_;  // per output
  std::vector<bool> constant_;
  std::vector<double> noise_, lml_;
  Eigen::MatrixXd design_;              // n x p, the basis at the training inputs (set by Factorise)
  std::vector<Eigen::MatrixXd> K_inv_;  // per output, n x n
  Eigen::MatrixXd alpha_;               // n x D
};

}  // namespace gaitlab
