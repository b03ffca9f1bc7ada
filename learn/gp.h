// Gaussian-process regression over one scalar input (the trotting speed, m/s), fitted with Ceres.
//
// Policies learned at a handful of speeds are generalised to every speed by regressing each policy
// parameter on speed.  One GaussianProcess object holds D outputs (e.g. the WCPG group or the GAIN
// group of a policy) observed at the same n training speeds.
//
// Model, per output d, on standardised targets y_d = (t_d - mean_d) / scale_d:
//
//   y_d ~ GP(0, k),   k(v, v') = sf2 * exp(-(v - v')^2 / (2 l^2)),
//   K   = [k(v_i, v_j)] + (sn2 + noise_variance_floor) I
//
// so far from the data the mean reverts to the sample mean of the output and the variance to
// sf2 * scale_d^2.  The hyperparameters theta = (log l, log sf2, log sn2) maximise
//
//   sum_d log p(y_d | v, theta)  +  log-normal priors on l, sf2, sn2
//
// with Ceres' GradientProblemSolver (line search, L-BFGS).  Ceres has no bounds for gradient
// problems, hence the log space and the weak priors, which keep theta finite when the data cannot
// pin it down (few speeds, noise-free targets, a linear trend).  The likelihood over a few speeds is
// often multimodal (short length scale + small noise vs. long length scale + large noise), so each
// fit runs 1 + `restarts` deterministic starts and keeps the best.  The gradient is analytic,
//
//   d log p / d theta_j = 1/2 tr((sum_d a_d a_d^T - D K^-1) dK/dtheta_j),   a_d = K^-1 y_d,
//
// and is checked against central finite differences at the optimum (GpFitSummary).
//
// Replicates.  Several targets at one input (policies learned at one speed with different seeds)
// are allowed; their scatter is the learning noise, which then identifies sn2 from data instead of
// leaving it to its prior (over distinct speeds alone the likelihood is nearly flat in sn2).  The
// leave-one-out figures hold out each input with all its replicates.
//
// Shared or per-output hyperparameters (GpOptions::shared_hyperparameters).  Recommended: shared,
// one GaussianProcess per parameter group (WCPG, GAIN).  With 6-8 speeds one output offers 6-8
// numbers for 3 hyperparameters, so its likelihood is flat: per-output length scales scatter and
// the noise-vs-signal split is arbitrary, which leaves the predictive sd overconfident.  On
// synthetic data sharing gave tighter length scales and better-calibrated +-2 sd bands with equally
// accurate means (the figures, and how they were measured, are in README.md).
// Sharing pools the whole group's standardised values into one 3-parameter fit, the
// per-output amplitude is already removed by the standardisation, and the group needs one Cholesky
// factorisation.  What sharing gives up: outputs that truly vary faster with speed than the rest
// are smoothed to the group's length scale, and the noise is taken as the same fraction of every
// output's spread.
// Split such parameters into their own group rather than fitting every output on its own.
//
// Tuning guide (the values below are in standardised target units unless said otherwise):
//   * Length scale at or below the speed spacing (the mean wiggles through every point and returns
//     to the mean in between): raise prior_length_scale_fraction or lower its log-sd.
//   * Noise swallows a clear trend (flat mean, large variance at the training speeds): lower
//     prior_noise_variance or its log-sd; policies learned by a stochastic search carry real noise,
//     so do not push it to zero.
//   * Different runs give different optima: raise restarts.
//   * Interpolation wanted (exact policies at the learned speeds): lower noise_variance_floor and
//     prior_noise_variance.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lib/config.h"

namespace gaitlab {

/// Most training inputs and outputs a saved GP may hold (GaussianProcess::FromJson refuses larger
/// files before allocating: n inputs cost an n x n factorisation, n x D targets are stored).
constexpr size_t kGpMaxInputs = 4096;
constexpr size_t kGpMaxOutputs = 65536;

/// How a GaussianProcess is fitted.  Priors are log-normal: median and standard deviation of the
/// logarithm (natural log; 1.0 means "within a factor e ~ 2.7 at one sigma").
struct GpOptions {
  // Each field's doc line is its VisitFields string below (also what `--help` lists).
  bool shared_hyperparameters{true};
  int restarts{4};
  int seed{1};
  int max_iterations{200};
  double function_tolerance{1e-10};
  double gradient_tolerance{1e-9};
  double parameter_tolerance{1e-10};
  double prior_length_scale_fraction{0.5};
  double prior_log_length_scale_sd{1.0};
  double prior_signal_variance{1.0};
  double prior_log_signal_variance_sd{1.5};
  double prior_noise_variance{0.01};
  double prior_log_noise_variance_sd{3.0};
  double restart_spread{2.0};
  double noise_variance_floor{1e-6};
  double gradient_check_step{1e-3};

  template <class V>
  void VisitFields(V& v) {
    v("shared_hyperparameters", shared_hyperparameters,
      "one (l, sf2, sn2) for all outputs, LMLs summed; false: one set per output");
    v("restarts", restarts, "L-BFGS starts after the first (at the prior medians), drawn from the priors");
    v("seed", seed, "seed of the restart draws (fits are deterministic for a given seed)");
    v("max_iterations", max_iterations, "L-BFGS iterations per start");
    v("function_tolerance", function_tolerance,
      "Ceres: stop when the relative change of the objective is below this");
    v("gradient_tolerance", gradient_tolerance,
      "Ceres: stop when the max-norm of the gradient (per log unit) is below this");
    v("parameter_tolerance", parameter_tolerance,
      "Ceres: stop when the relative step in log hyperparameters is below this");
    v("prior_length_scale_fraction", prior_length_scale_fraction,
      "prior median of the length scale, fraction of the training input span");
    v("prior_log_length_scale_sd", prior_log_length_scale_sd, "prior sd of log length scale");
    v("prior_signal_variance", prior_signal_variance,
      "prior median of the signal variance sf2 (standardised units^2)");
    v("prior_log_signal_variance_sd", prior_log_signal_variance_sd, "prior sd of log signal variance");
    v("prior_noise_variance", prior_noise_variance,
      "prior median of the noise variance sn2 (standardised units^2)");
    v("prior_log_noise_variance_sd", prior_log_noise_variance_sd, "prior sd of log noise variance");
    v("restart_spread", restart_spread, "restart draws clipped to this many prior sds from the median");
    v("noise_variance_floor", noise_variance_floor,
      "fixed variance added to the kernel diagonal (standardised units^2): noise sd >= sqrt(floor) target sd");
    v("gradient_check_step", gradient_check_step,
      "step of the (fourth-order) central differences of the gradient check (log units)");
  }

  /// False, with the offending field named in `why`, if an option is out of range.
  bool IsValid(std::string* why) const;
};

/// Kernel hyperparameters of one output (or of a shared group).
struct GpHyperparameters {
  double length_scale{1.0};     ///< l, input units (m/s)
  double signal_variance{1.0};  ///< sf2, standardised target units^2
  double noise_variance{0.01};  ///< sn2, standardised target units^2 (noise_variance_floor comes on top)

  /// (log l, log sf2, log sn2): the coordinates the optimiser works in.
  Eigen::Vector3d ToLog() const;
  static GpHyperparameters FromLog(const Eigen::Vector3d& log_hyper);
};

/// Training data: row i of `targets` holds the D outputs observed at inputs[i].
struct GpData {
  std::vector<double> inputs;                ///< training inputs (speeds, m/s): >= 2, finite, distinct, any order
  std::vector<std::vector<double>> targets;  ///< targets[i][d], original units; every row the same length >= 1
  std::vector<std::string> output_names;     ///< optional, one per output: used in error messages and JSON
};

/// Throws Error naming the row, output or input if `data` cannot be fitted: fewer than 2 distinct
/// inputs, non-finite inputs, row count or row length mismatch, non-finite targets, wrong number of
/// names.  Inputs within 1e-9 (relative to max(1, |v|)) of each other are replicates of one input
/// (e.g. policies learned at one speed with different seeds): allowed, and their scatter is what
/// identifies the noise variance.
void ValidateGpData(const GpData& data);

/// The rows of each distinct input (replicates together), blocks in ascending input order.
std::vector<std::vector<Eigen::Index>> InputBlocks(const std::vector<double>& inputs);

/// Leave-block-out of a Gaussian model y ~ N(0, K) (K with the noise on its diagonal), closed form
/// from P = K^-1 and alpha = K^-1 y: for each block I, y_I - E[y_I | y_-I] = (P_II)^-1 alpha_I and
/// Cov[y_I | y_-I] = (P_II)^-1 (GPML eq. 5.12 for blocks).  Fills the residual and the variance
/// (diagonal of that covariance) of every row.
void LeaveBlocksOut(const Eigen::MatrixXd& K_inv, const Eigen::VectorXd& alpha,
                    const std::vector<std::vector<Eigen::Index>>& blocks, Eigen::VectorXd* residual,
                    Eigen::VectorXd* variance);

/// How the hyperparameters of one output were found.  In shared mode every output of the group
/// carries the group's hyperparameters, Ceres outcome and gradient check.
struct GpFitSummary {
  std::string output_name;
  bool constant_target{false};       ///< output constant over the inputs: not fitted, predicted exactly, variance 0
  bool fitted{false};                ///< false when the hyperparameters were given (WithHyperparameters) or constant
  GpHyperparameters hyperparameters;
  double log_marginal_likelihood{0.0};  ///< this output's log p(y_d | v, theta) at the result (standardised, no prior)
  /// -log posterior (up to a constant) of its hyperparameters: the minimised value after Fit; the
  /// same function at the given values after WithHyperparameters (+inf for a noise variance of 0).
  /// Shared hyperparameters: summed over the group's outputs, with the prior counted once.
  double objective{0.0};
  std::string termination_type;         ///< Ceres termination type of the best start (CONVERGENCE, NO_CONVERGENCE, ...)
  std::string message;                  ///< Ceres message of the best start
  std::string brief_report;             ///< Ceres BriefReport() of the best start
  int starts{0};                        ///< L-BFGS starts run (1 + restarts)
  int restarts{0};                      ///< starts after the first
  int successful_starts{0};             ///< starts that ended at a finite objective
  int best_start{-1};                   ///< index of the start that won (0: at the prior medians)
  int iterations{0};                    ///< L-BFGS iterations of the best start
  double gradient_check_error{0.0};     ///< analytic vs central-difference LML gradient at the result (see CheckGpGradient)
  double loo_rmse{0.0};                 ///< leave-one-out RMSE, original units
  double loo_mean_squared_z{0.0};       ///< mean of (LOO residual^2 / LOO variance): ~1 when the variances are calibrated
};

/// Mean and variance of every output at one input, original units.
struct GpPrediction {
  Eigen::VectorXd mean;      ///< per output
  Eigen::VectorXd variance;  ///< per output, units^2: of the latent function, or of a new observation if asked
};

/// Leave-one-input-out predictions at the training inputs: each distinct input is held out with all
/// its replicates and predicted from the other inputs (LeaveBlocksOut; without replicates exactly
/// GPML eq. 5.12), with the fitted hyperparameters and standardisation held fixed (no refit).
struct GpLooResult {
  Eigen::MatrixXd mean;              ///< n x D: prediction at row i from the rows at other inputs, original units
  Eigen::MatrixXd variance;          ///< n x D: its variance for an observation (noise included), units^2
  Eigen::MatrixXd residual;          ///< n x D: target - mean, original units
  Eigen::VectorXd rmse;              ///< per output, original units
  Eigen::VectorXd mean_squared_z;    ///< per output: mean of residual^2 / variance
};

/// log p(Y | x, theta) summed over the columns of the standardised targets Y (n x D), with
/// K = k(x, x) + (exp(log_hyper[2]) + noise_floor) I.  Fills `gradient` (d/d log_hyper) if not
/// null.  Returns false (and leaves outputs unspecified) if K is not numerically positive definite
/// or the result is not finite.
bool GpLogMarginalLikelihood(const Eigen::VectorXd& x, const Eigen::MatrixXd& Y,
                             const Eigen::Vector3d& log_hyper, double noise_floor, double* lml,
                             Eigen::Vector3d* gradient);

/// Analytic LML gradient next to central finite differences in each log hyperparameter, with the
/// fourth-order stencil (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h, h = `step` (1e-3 suits).
struct GpGradientCheck {
  Eigen::Vector3d analytic = Eigen::Vector3d::Zero();
  Eigen::Vector3d numeric = Eigen::Vector3d::Zero();
  /// max_j |analytic_j - numeric_j| / max(1, max_j |analytic_j|): relative to the gradient's size,
  /// and an absolute error near a stationary point, where a relative one means nothing.
  double error{0.0};
  bool ok{false};  ///< false if an evaluation failed (K not positive definite)
};
GpGradientCheck CheckGpGradient(const Eigen::VectorXd& x, const Eigen::MatrixXd& Y,
                                const Eigen::Vector3d& log_hyper, double noise_floor, double step);

/// A fitted GP over speed: data, standardisation, hyperparameters and factorisations (const after
/// construction, so predictions can run from many threads).
class GaussianProcess {
 public:
  /// An empty model; everything but empty() and the JSON readers throws on it.
  GaussianProcess() = default;

  /// Validates data and options (throws Error naming the culprit) and fits the hyperparameters.
  /// Numerical trouble (a start that fails, no convergence) is reported in summaries(), not thrown.
  static GaussianProcess Fit(const GpData& data, const GpOptions& options = {});

  /// Conditions on `data` with given hyperparameters, no optimisation: one set for all outputs or
  /// one per output.  Options other than noise_variance_floor only matter for the record.
  static GaussianProcess WithHyperparameters(const GpData& data,
                                             const std::vector<GpHyperparameters>& hyperparameters,
                                             const GpOptions& options = {});

  bool empty() const { return inputs_.size() == 0; }
  int num_outputs() const { return static_cast<int>(targets_.cols()); }
  int num_inputs() const { return static_cast<int>(inputs_.size()); }
  const GpOptions& options() const { return options_; }
  const std::vector<std::string>& output_names() const { return names_; }
  const Eigen::VectorXd& inputs() const { return inputs_; }
  const Eigen::MatrixXd& targets() const { return targets_; }    ///< n x D, original units
  const Eigen::VectorXd& target_mean() const { return mean_; }    ///< per output
  const Eigen::VectorXd& target_scale() const { return scale_; }  ///< per output (1 for constant outputs)
  /// n x D: (targets - mean) / scale, 0 for a constant output: what the kernel models.
  const Eigen::MatrixXd& standardised_targets() const { return standardised_; }
  /// True for an output constant over the inputs (not fitted, predicted exactly).
  bool constant_output(int d) const { return constant_.at(static_cast<size_t>(d)); }
  const std::vector<GpFitSummary>& summaries() const { return summaries_; }  ///< one per output
  const GpHyperparameters& hyperparameters(int output) const;

  double min_input() const { return inputs_.minCoeff(); }
  double max_input() const { return inputs_.maxCoeff(); }
  /// True if `input` lies outside the training range (the mean there reverts to the output mean).
  bool Extrapolates(double input) const { return input < min_input() || input > max_input(); }

  /// Predictive mean and variance of every output at `input` (finite, any value).  The variance is
  /// the latent function's; with `include_noise` that of a new observation (noise + floor added).
  GpPrediction Predict(double input, bool include_noise = false) const;
  /// What Predict needs for output d, for the gait-table runtime (learn/runtime/gait_runtime.h):
  /// {"kind": "gp" or "constant", "mean", "scale", "length_scale", "signal_variance", "noise"
  /// (noise variance + floor), "alpha" (n), "chol" (the n x n lower factor, column-major)}.
  Json RuntimeOutput(int d) const;

  /// Leave-one-out predictions at the training inputs (see GpLooResult).  The standardisation's
  /// mean includes the held-out speed, so far from the others the prediction reverts to a mean that
  /// has seen it; `reestimate_mean` re-centres on the mean of the remaining rows instead (direct
  /// conditioning, no closed form), the honest figure when comparing with models that estimate
  /// their own mean (PolynomialSpeedModel).
  GpLooResult LeaveOneOut(bool reestimate_mean = false) const;

  /// The model as JSON: options, data, standardisation, hyperparameters and summaries.
  Json ToJson() const;
  /// Reads what ToJson wrote; errors name `source` and the field.  Predicts exactly as the saved model.
  static GaussianProcess FromJson(const Json& j, const std::string& source);
  void Save(const std::string& path) const;  ///< atomic write of ToJson()
  static GaussianProcess Load(const std::string& path);

 private:
  static GaussianProcess Build(const GpData& data, const GpOptions& options);
  void Standardise();         // standardised_ from targets_, mean_, scale_, constant_
  void Factorise();           // Cholesky factors, alphas and per-output LMLs from hyperparameters
  // Outputs fitted together (one group of every non-constant output when shared, else one each).
  std::vector<std::vector<Eigen::Index>> HyperparameterGroups(bool shared) const;
  // -log posterior of hyperparameters h for a group of outputs (Fit's objective).
  double NegativeLogPosteriorOf(const std::vector<Eigen::Index>& group, const GpHyperparameters& h,
                                const GpOptions& options) const;
  void ComputeLooSummaries();
  void RequireModel(const char* what) const;

  GpOptions options_;
  std::vector<std::string> names_;
  Eigen::VectorXd inputs_;
  Eigen::MatrixXd targets_;       // n x D, original units
  Eigen::VectorXd mean_, scale_;  // per output
  std::vector<bool> constant_;    // per output
  Eigen::MatrixXd standardised_;  // n x D
  std::vector<GpHyperparameters> hyper_;  // per output
  std::vector<GpFitSummary> summaries_;   // per output
  std::vector<Eigen::MatrixXd> chol_;     // per output: lower Cholesky factor of K (empty if constant)
  Eigen::MatrixXd alpha_;                 // n x D: K^-1 y_d (zero column if constant)
};

}  // namespace gaitlab
