// Speed model: trot policies learned at a few speeds, generalised to every speed by regression of
// each learned parameter on speed (Gaussian-process regression as in Pontón et al. 2014, §IV,
// Fig. 6, or a constant or linear model where the data say no more), and the gait table that
// samples it on a speed grid.
//
// Inputs.  One TrotPolicy per learned speed, or several (replicates: LoadLearnedPolicies).  Only the learned parameters are
// regressed: the WCPG set {H, L, d, f, V} and the GAIN set (GainPolicy::Flatten(): 3N stiffness
// weights, 3N damping weights and the four trunk gains).  Everything else in WcpgParams (gait,
// k_coup, alpha, substeps, ...) and the Von Mises basis (N, ι) must be the same in every policy and
// is copied into every prediction: regressing a constant the learner never touched would only add
// noise, and a set of policies that disagree on it was not learned under one setting.  Before the
// fit, `gaitlab fit` and `gaitlab table` screen the policies by their learning runs' final
// validation (ScreenLearnedPolicies; speed_model.screen): a policy that fell there or lost more of
// its speed than the initial policy did (and more than the cost's 2% speed floor) is left out and
// named.
//
// Groups.  Four GaussianProcess objects (and their constant and linear alternatives).  The gain groups share one set of hyperparameters (l,
// sf2, sn2) over their outputs (see learn/gp.h for why sharing is the better choice with 6-8
// speeds and many outputs); the WCPG group fits each of its five parameters its own:
//   * "wcpg"  {H, L, d, f, V}: the stride geometry and timing.  Per-parameter hyperparameters
//             (SpeedModelOptions::wcpg_gp.shared_hyperparameters = false by default): the five
//             follow the speed with very different scatter (V and L almost linearly, f and d with
//             the learner's noise on top), so one shared noise level would smooth V and L as much
//             as f.  Five outputs of very different character gain nothing from pooling; 24
//             weights of one profile do.  Choose per group on leave-one-speed-out error (the fit
//             summary); the figures measured on the shipped HyQ policies are in README.md.
//   * "kp"    the 3N stiffness weights: N neighbouring samples over phase of three joint
//             stiffness profiles.  Neighbouring weights describe one smooth profile, so they
//             change with speed together; they share units (Nm/rad) and the learner's exploration.
//   * "kd"    the 3N damping weights, for the same reasons, kept apart from "kp" because damping
//             is tuned on a different scale (Nm s/rad, some 10-50x smaller) and trades off against
//             stiffness, so its speed dependence need not follow the stiffness's.
//   * "trunk" {kp_roll, kd_roll, kp_pitch, kd_pitch}: a different controller (trunk attitude, not
//             joints), without a phase, whose needs grow with the trunk's angular excursions.
// Each output is standardised by its own mean and spread before the shared fit, so the groups pool
// shapes of the speed dependence, not magnitudes.  If one parameter clearly varies faster with
// speed than the rest of its group (the fit summary's leave-one-speed-out error flags it), give it
// its own group rather than fitting every parameter alone.
//
// Replicates.  Several policies learned at one speed (different seeds) are replicates: their
// scatter is the learning noise, measured from data.  The GP fits all of them, which identifies
// its noise variance (over one policy per speed the likelihood is nearly flat in it and the prior
// decides); the report also gives each parameter's pooled within-speed sd.  With replicates a
// group with no speed information gets a flat GP (small sf2, noise ~ the spread): its mean, with
// the spread of the learned values as its sd.
//
// Constant, linear or GP (SpeedModelOptions::model).  Every fit also scores two simple
// alternatives on the same data, on leave-one-speed-out error (each learned speed held out with
// its replicates and predicted from the others):
//   constant  the mean over every learned policy (PolynomialSpeedModel degree 0),
//   linear    a straight line in speed (degree 1),
//   gp        the squared-exponential GP above;
// the score is the RMS over the group's outputs of (leave-one-speed-out RMSE / the output's spread
// over the learned policies): 1 is no better than predicting the mean.  model = auto predicts each
// group with the simplest model within simpler_within of the best score (for the whole group when
// it shares GP hyperparameters, kp/kd/trunk; parameter by parameter in the WCPG group, whose five
// parameters follow the speed very differently).  The default is gp: on the tables shipped until
// 2026-12-23 the parameter-wise choice gave generalised policies of higher cost (ANYmal B
// 4.23-4.83 vs 3.96-3.99 with the GP; Solo12 fell at 0.87 m/s), because a learned policy's gains
// are co-adapted with its WCPG, which a per-parameter error cannot see; on the re-learned ones
// it is mixed (README, "A speed model that says what it knows").
// The report gives every candidate's score, calibration and log marginal likelihood, what auto
// would choose, and why the model in use was used.
//
// Which sd.  SpeedPrediction::sd (and the gait table's "sd") is the sd of a *newly learned policy*
// at that speed: the uncertainty of the model's mean plus the learning noise.  That is what a
// policy learned there would differ from the prediction by, and what the leave-one-speed-out check
// tests: the calibration of a group is the RMS over its held-out policies and outputs of
// (error / predicted sd), ~1 when the sd is honest (too small an sd gives >> 1).  sd_mean is the sd
// of the model's mean alone (latent function, no learning noise).
//
// Predictions are the model's means, then clamped to what the controller accepts (SpeedModelOptions:
// d within [min_duty, max_duty], H >= min_step_height, f >= min_frequency, gains >= 0); every
// clamped parameter is named in SpeedPrediction::clamped and in the gait table.  Sds are of the
// unclamped mean.  Outside the
// learned speed range the mean reverts to the mean over the learned policies and the sd grows to the
// prior's: Extrapolates() and the table's `extrapolated` flag mark those speeds.
//
// Phase profiles and their sd.  A scheduled gain is linear in its weights, g(φ) = Σ a_i(φ) w_i with
// the normalised activations a_i(φ) = ψ_i(φ) / Σ_j ψ_j(φ) (gait/von_mises.h).  The model's weights
// are independent (one GP per output; sharing hyperparameters correlates nothing), so
//     var g(φ) = Σ_i a_i(φ)² var(w_i).
// That independence is the model's assumption, not a property of the learned policies: if the
// learner moves neighbouring weights together, the true spread of g(φ) is larger than this (up to
// (Σ a_i sd_i)² for fully correlated weights).
//
// Tuning guide
//   * Leave-one-speed-out error of a parameter large next to its spread over the learned speeds:
//     the speeds are too far apart for how fast it changes (learn an intermediate speed), or the
//     learner's noise dominates (raise the group's prior_noise_variance, see learn/gp.h).
//   * Mean wiggles between learned speeds: raise the group's prior_length_scale_fraction.
//   * Predictions clamped inside the learned range: the data themselves sit near the limit;
//     check the policies; clamping outside the range is the mean reverting, usually harmless.
//   * Table too coarse for the profiles' features: raise phase_samples (the grid in speed only
//     needs to be finer than the groups' length scales; 0.05 m/s is far finer).
#pragma once

#include <string>
#include <vector>

#include "gait/trot_policy.h"
#include "learn/gp.h"
#include "learn/trend_model.h"
#include "lib/config.h"

namespace gaitlab {

/// Most Von Mises bases per gain a model or gait table file may declare, and most learned speeds
/// a model file may list: larger values are refused before anything is allocated for them.
constexpr int kMaxSpeedModelBases = 256;
constexpr size_t kMaxLearnedSpeeds = 1000;

/// A policy learned for one speed.
struct LearnedPolicy {
  double speed{0.0};   ///< m/s, the commanded speed it was learned for (>= 0, finite)
  TrotPolicy policy;   ///< the learned WCPG and GAIN parameters
  std::string source;  ///< where it came from (file path), for messages and the model's record
};

/// Reads every DIR/*/policy.json and every DIR/*.json that is a policy (an object with "wcpg" and
/// "gains"), each with a numeric top-level "speed" (m/s); other JSON files in DIR (a model, a gait
/// table) are skipped.  Returned sorted by speed and validated with ValidateLearnedPolicies.
/// Throws Error naming the file for unreadable or malformed files, a policy without "speed", and
/// everything ValidateLearnedPolicies rejects; naming DIR if it holds fewer than 2 policies.
std::vector<LearnedPolicy> LoadLearnedPolicies(const std::string& dir);

/// The verdict on one learned policy from its learning folder's final check (learn.json's
/// "validation": `validate` s of the learned and of the initial policy from exact starts, longer
/// than the rollouts PI2 saw).  A policy is dropped from the speed model when that run fell, or
/// when it ran further from its target speed than the initial policy did and than the cost's
/// speed-error floor (TrotCostFloors::speed, 2%: with trot.speed_loop the initial policy holds its
/// speed to a fraction of a per cent, and the cost does not weigh errors below the floor more):
/// PI2 only sees its rollouts, and a policy that holds its speed for them but loses it later (a
/// stumble, a drift in heading) is not a gait for that speed; fitted, it pulls the model's
/// neighbouring speeds with it.
struct PolicyScreen {
  std::string source;    ///< the policy file
  double speed{0.0};     ///< m/s, its learned speed
  bool kept{true};       ///< false: left out of the fit
  std::string reason;    ///< why it was left out ("" when kept or when there is nothing to judge by)
  Json ToJson() const;
};

/// Screens `policies` (PolicyScreen) by the learn.json beside each policy file; a policy without
/// one, or whose learn.json has no validation, is kept.  Removes the dropped policies from
/// `policies` and returns one verdict per input policy, in input order.  Throws Error naming the
/// learn.json if it is unreadable or its validation lacks the fields the verdict needs.
std::vector<PolicyScreen> ScreenLearnedPolicies(std::vector<LearnedPolicy>* policies);

/// The verdicts as a JSON array of PolicyScreen::ToJson (fit's and table's "screened").
Json ToJson(const std::vector<PolicyScreen>& verdicts);

/// The verdicts as report lines: "screened (learn.json validation): K of N policies fitted", then
/// one line per policy left out, with its reason.
std::string ScreenReport(const std::vector<PolicyScreen>& verdicts);

/// ScreenLearnedPolicies, then ValidateLearnedPolicies on what is left, naming `where` (the
/// folder or job) and the dropped policies if fewer than 2 distinct speeds remain.
std::vector<PolicyScreen> ScreenAndCheck(std::vector<LearnedPolicy>* policies, const std::string& where);

/// Throws Error naming the culprit's source (both sources for a pair) unless the policies can be
/// fitted: at least 2 distinct speeds (1e-9 m/s; policies at one speed are replicates); speeds
/// finite and >= 0; no NaN/inf parameter; the same
/// number of Von Mises bases and basis width ι; the same fixed WCPG fields (named in the message).
void ValidateLearnedPolicies(const std::vector<LearnedPolicy>& policies);

/// How a group's parameters follow the speed (see the file comment).
enum class SpeedModelKind : int { kConstant = 0, kLinear = 1, kGp = 2 };
constexpr int kNumSpeedModelKinds = 3;
/// "constant", "linear", "gp".
const char* SpeedModelKindName(SpeedModelKind kind);
/// The kind named `name`; throws Error naming `where` and the choices otherwise.
SpeedModelKind SpeedModelKindFromName(const std::string& name, const std::string& where);

/// The four parameter groups, in the order of SpeedModel::ParameterNames().
enum SpeedGroup : int { kGroupWcpg = 0, kGroupKp = 1, kGroupKd = 2, kGroupTrunk = 3 };
constexpr int kNumSpeedGroups = 4;
/// "wcpg", "kp", "kd", "trunk".
const char* SpeedGroupName(int group);

/// How a SpeedModel is fitted, clamped and tabulated.  The GP options of each group are separate
/// structs (bind them as config groups "gp_wcpg", "gp_kp", "gp_kd", "gp_trunk").
struct SpeedModelOptions {
  GpOptions wcpg_gp = PerParameter();  ///< GP fit of {H, L, d, f, V}: hyperparameters per parameter
  GpOptions kp_gp;     ///< GP fit of the 3N stiffness weights
  GpOptions kd_gp;     ///< GP fit of the 3N damping weights
  GpOptions trunk_gp;  ///< GP fit of the four trunk gains
  // The fields below are documented once, by their VisitFields strings (also what --help lists).
  double grid_min{0.0};
  double grid_max{2.1};
  double grid_step{0.05};
  int phase_samples{64};
  double min_duty{0.05};
  double max_duty{0.95};
  double min_step_height{0.005};
  double min_frequency{0.1};
  std::string model{"gp"};
  double simpler_within{0.05};
  bool screen{true};

  /// GpOptions with shared_hyperparameters = false (the WCPG group's default).
  static GpOptions PerParameter() {
    GpOptions o;
    o.shared_hyperparameters = false;
    return o;
  }
  const GpOptions& gp(int group) const;
  GpOptions& gp(int group);

  template <class V>
  void VisitFields(V& v) {
    v("grid_min", grid_min, "m/s, first speed of the gait table");
    v("grid_max", grid_max, "m/s, last speed of the gait table (included if on the step)");
    v("grid_step", grid_step, "m/s, spacing of the gait table");
    v("phase_samples", phase_samples, "phases per gain profile in the table, uniform over [0, 2pi)");
    v("min_duty", min_duty, "lower clamp of predicted duty factors (WcpgParams requires d in (0, 1))");
    v("max_duty", max_duty, "upper clamp of predicted duty factors");
    v("min_step_height", min_step_height, "m, lower clamp of predicted step heights (H must be > 0)");
    v("min_frequency", min_frequency, "Hz, lower clamp of predicted stride frequencies (f must be > 0)");
    v("model", model,
      "model of every group: gp (default), constant, linear, or auto (chosen per group on leave-one-speed-out error)");
    v("simpler_within", simpler_within,
      "auto: the simplest model whose leave-one-speed-out score is within this fraction of the best wins");
    v("screen", screen,
      "leave out a learned policy whose final validation run (learn.json) fell or missed its speed by more than "
      "the initial policy's and than 2% (ScreenLearnedPolicies)");
  }
  /// False, naming the field (and the group for GP options), if an option is out of range.
  bool IsValid(std::string* why) const;
};

/// Leave-one-speed-out error of one parameter (GaussianProcess::LeaveOneOut: each learned speed
/// predicted from the others with the fitted hyperparameters held fixed).
struct SpeedParameterLoo {
  std::string name;        ///< "H", ..., "kp_haa[0]", ..., "kd_pitch"
  std::string group;       ///< "wcpg", "kp", "kd", "trunk"
  double min{0.0};         ///< smallest learned value
  double max{0.0};         ///< largest learned value
  double rmse{0.0};        ///< RMS of the LOO residuals, parameter units
  double max_abs{0.0};     ///< largest |LOO residual|, parameter units
  double relative{0.0};    ///< rmse / (max - min); 0 for a constant parameter
  double mean_squared_z{0.0};  ///< mean residual^2 / LOO variance: ~1 when the sd is calibrated
  /// Pooled within-speed sd of the replicates (learning noise from data); 0 without replicates.
  double replicate_sd{0.0};
  /// The chosen model's noise sd (parameter units): what it takes the learning noise to be.
  double model_noise_sd{0.0};
  SpeedModelKind model{SpeedModelKind::kGp};  ///< the model that predicts it
};

/// How one group was fitted.
struct SpeedGroupSummary {
  std::string group;
  int outputs{0};                  ///< parameters in the group
  int constant_outputs{0};         ///< of them constant over the learned speeds (not fitted)
  bool shared{true};               ///< one set of hyperparameters for the group (GpOptions::shared_hyperparameters)
  GpHyperparameters hyperparameters;  ///< the shared set (of the first fitted output if not shared: see per_output)
  /// Not shared: each fitted output's own set and log marginal likelihood, in output order.
  struct Output {
    std::string name;
    GpHyperparameters hyperparameters;
    double log_marginal_likelihood{0.0};
  };
  std::vector<Output> per_output;
  /// The model used for the group's predictions (of its first parameter when per_output_models),
  /// each parameter's, and every candidate's figures (each candidate for the whole group).
  SpeedModelKind model{SpeedModelKind::kGp};
  std::vector<SpeedModelKind> output_models;
  bool per_output_models{false};  ///< chosen parameter by parameter (a group without shared hyperparameters)
  double loso_score{0.0};         ///< of the chosen models
  std::vector<SpeedModelKind> auto_models;  ///< what model = auto chooses, per parameter (whatever was set)
  struct Candidate {
    SpeedModelKind kind{SpeedModelKind::kGp};
    double loso_score{0.0};   ///< RMS over outputs of leave-one-speed-out RMSE / spread (1 = the mean's)
    double calibration{0.0};  ///< RMS of leave-one-speed-out error / predicted sd of a new policy (~1)
    double log_marginal_likelihood{0.0};  ///< summed over outputs, standardised units
  };
  std::vector<Candidate> candidates;  ///< constant, linear, gp
  double calibration{0.0};            ///< of the chosen models
  std::string reason;                 ///< why the model was chosen
  int replicate_speeds{0};            ///< learned speeds with more than one policy
  double log_marginal_likelihood{0.0};  ///< summed over the group's outputs (standardised units)
  double gradient_check_error{0.0};     ///< worst over the group (see CheckGpGradient)
  std::string termination_type;         ///< Ceres outcome of the best start ("" if nothing fitted)
  int iterations{0};
};

/// Outcome of SpeedModel::Fit: per group and per parameter.
struct SpeedModelSummary {
  std::vector<double> speeds;               ///< learned speed of every policy, ascending (replicates repeat)
  std::vector<SpeedGroupSummary> groups;    ///< one per SpeedGroup
  std::vector<SpeedParameterLoo> parameters;  ///< one per regressed parameter, ParameterNames() order
  /// A readable multi-line report: groups, then one line per parameter.
  std::string Report() const;
  Json ToJson() const;
};

/// A prediction of every regressed parameter at one speed.
struct SpeedPrediction {
  double speed{0.0};
  bool extrapolated{false};          ///< outside [min, max] learned speed
  TrotPolicy policy;                 ///< the clamped means, fixed fields copied
  std::vector<double> mean;          ///< per parameter (ParameterNames() order), clamped
  std::vector<double> raw_mean;      ///< per parameter, the GP mean before clamping
  std::vector<double> sd;            ///< per parameter, sd of a newly learned policy (learning noise included)
  std::vector<double> sd_mean;       ///< per parameter, sd of the model's mean alone
  std::vector<std::string> clamped;  ///< names of the parameters that were clamped
};

/// Names of the regressed parameters for N bases: H, L, d, f, V, then GainPolicy::FlatNames().
std::vector<std::string> SpeedParameterNames(int n_bases);

/// A policy from regressed parameter values (SpeedParameterNames() order), the fixed WCPG fields
/// (every WcpgParams field but H, L, d, f, V) and the Von Mises basis.  Throws Error naming
/// `source` and the field unless the sizes match and the result is a valid policy.
TrotPolicy PolicyFromValues(const std::vector<double>& values, const Json& fixed_wcpg, int n_bases,
                            double intersection, const std::string& source);

/// The fitted model (const after Fit/Load: predictions can run from many threads).
class SpeedModel {
 public:
  /// Validates the policies and options (Error naming the culprit) and fits the four groups.
  static SpeedModel Fit(const std::vector<LearnedPolicy>& policies, const SpeedModelOptions& options = {});

  /// The clamped mean policy at `speed` (finite, m/s); fills `detail` with means, sds and clamps.
  TrotPolicy Predict(double speed, SpeedPrediction* detail = nullptr) const;
  SpeedPrediction PredictDetail(double speed) const;
  /// True outside [min, max] of the learned speeds.
  bool Extrapolates(double speed) const { return speed < speeds_.front() || speed > speeds_.back(); }

  /// Names of the regressed parameters: H, L, d, f, V, then GainPolicy::FlatNames().
  const std::vector<std::string>& ParameterNames() const { return names_; }
  /// Learned speed of every policy, ascending (a speed with replicates appears once per policy).
  const std::vector<double>& speeds() const { return speeds_; }
  const std::vector<std::string>& sources() const { return sources_; }  ///< per policy
  /// The learned parameter values, one row per policy, ParameterNames() order.
  const std::vector<std::vector<double>>& training_values() const { return values_; }
  const GaussianProcess& group(int g) const { return gps_[g]; }
  /// The model that predicts group g (throws Error if its parameters have different models).
  SpeedModelKind group_model(int g) const;
  /// The model that predicts parameter k (ParameterNames() order).
  SpeedModelKind parameter_model(int parameter) const;
  /// Group of each parameter (ParameterNames() order).
  SpeedGroup GroupOf(int parameter) const;
  /// The model in the form the gait-table runtime reads (learn/runtime/gait_runtime.h, format
  /// "gaitlab-gait-runtime"): per parameter the chosen predictor's fitted quantities, the clamps,
  /// the learned range and the basis; written by `fit` and `table` as runtime.json.
  Json RuntimeJson() const;
  const SpeedModelOptions& options() const { return options_; }
  int n_bases() const { return n_bases_; }
  double intersection() const { return intersection_; }
  /// The fixed WCPG fields (every field but H, L, d, f, V), as in the policies.
  const Json& fixed_wcpg() const { return fixed_wcpg_; }

  /// A policy with the fixed fields and basis of the model and the given parameter values
  /// (ParameterNames() order).  Throws Error unless values.size() matches and the result is valid.
  TrotPolicy MakePolicy(const std::vector<double>& values) const;

  /// Fit summary, recomputed from the groups (the same after Load).
  SpeedModelSummary Summary() const;

  /// model.json: format, options, fixed fields, basis, learned speeds and sources, the four GPs.
  Json ToJson() const;
  static SpeedModel FromJson(const Json& j, const std::string& source);
  void Save(const std::string& path) const;  ///< atomic
  static SpeedModel Load(const std::string& path);

 private:
  SpeedModelOptions options_;
  std::vector<std::string> names_;
  std::vector<double> speeds_;
  std::vector<std::string> sources_;
  std::vector<std::vector<double>> values_;
  std::vector<GaussianProcess> gps_;        // kNumSpeedGroups
  std::vector<PolynomialSpeedModel> constant_, linear_;  // kNumSpeedGroups each
  std::vector<std::vector<SpeedModelKind>> kinds_;  // [group][output]: the model each parameter is predicted by
  GpPrediction PredictKind(int g, SpeedModelKind kind, double speed, bool include_noise) const;
  GpPrediction PredictGroup(int g, double speed, bool include_noise) const;
  GpLooResult LeaveOneOutChosen(int g) const;
  GpLooResult LeaveOneOutGroup(int g, SpeedModelKind kind) const;
  void ChooseModels();
  std::vector<SpeedModelKind> AutoModels(int g) const;
  std::vector<int> group_begin_;            // first parameter of each group, kNumSpeedGroups + 1
  int n_bases_{8};
  double intersection_{0.3};
  Json fixed_wcpg_;
};

}  // namespace gaitlab
