// PI2: policy improvement with path integrals, for any parameter vector theta.
//
// Two update rules, chosen by Pi2Options::mode:
//   * "episodic" (PI^BB, a (mu_W, lambda) evolution strategy): each rollout k has one total cost
//     J_k; weights P_k = exp(-h (J_k - min J)/(max J - min J)) / sum, and the new mean is
//     theta + sum_k P_k eps_k.  Use this for gait-level costs of a periodic, quasi-open-loop
//     policy: it converges at least as fast as the time-dependent rule there.
//   * "time_dependent" (PI2 of Theodorou, Buchli & Schaal 2010): each rollout returns a cost per
//     time step, a terminal cost and the basis vector g_t of every step; each step i gets its own
//     cost-to-go S_i, weights P_i and projected update sum_k P_ik M_ik eps_k, with
//     M = Sigma g g^T / (g^T Sigma g), and the per-step updates are averaged over time with
//     weights (N - i) |g_j,i|.
// Both explore with eps ~ N(0, Sigma), constant during a rollout.  Sigma either follows a decay
// schedule with a floor, or is adapted from the weighted samples (PI2-CMA) within bounds.
//
// Ask / evaluate / tell:
//     Pi2Optimizer opt(problem, options);
//     while (!opt.done()) {
//       const auto& samples = opt.Samples();            // K samples, a pure function of
//       std::vector<Pi2RolloutCost> costs(samples.size()); //   (state, seed, update, rollout)
//       ... evaluate samples[k].theta, in parallel, however the caller likes ...
//       Pi2UpdateSummary s = opt.Update(costs);          // new mean: opt.mean()
//     }
// or opt.Optimize(cost_function, threads).  ToJson()/FromJson() save and restore the whole state
// between two updates; a restored optimizer continues exactly as the original would have.
//
// Coordinates.  Pi2Problem::scale s_j is "one unit of exploration" of parameter j, in that
// parameter's units.  Exploration is specified in these scaled units: Sigma = S C S with
// S = diag(s), and C = initial_stddev^2 I at the start.  So a problem whose parameters have very
// different units (metres, hertz, N m/rad) needs one set of noise options, not one per parameter.
//
// Bounds.  Samples are folded back into [lower, upper] by *reflection* at the bounds (default;
// keeps the sample density continuous, with no point mass on the bound) or *clipped* onto them
// (bound_handling = "clip").  The update uses the sample actually evaluated, eps_k = theta_k - mean,
// and the new mean is clipped into the box (in episodic mode it is a convex combination of
// in-box samples, so it is already there).
//
// Reuse of the best rollouts ("elitist importance mixing", as in Schaal's and usc-clmc's code):
// the `reused` best samples of update u (by total cost; a non-finite cost is never reused) fill
// the first slots of update u+1 with their parameters unchanged; the remaining slots are fresh
// draws from N(mean_{u+1}, Sigma_{u+1}).  Their eps is recomputed against the new mean.  With
// reevaluate_reused = true (default) the caller evaluates them again and supplies the new costs
// (needed when rollouts are noisy); with false, their stored results are used and
// Pi2Sample::needs_evaluation is false.  The importance weight p_new/p_old is *not* applied (it
// is 1, as in every public implementation): this is recycling of elites, not unbiased importance
// sampling, which is why reused <= rollouts/2 is enforced.
//
// Covariance adaptation (PI2-CMA): C_samples = sum_k P_k e_k e_k^T with e_k = S^-1 (theta_k -
// old mean), over the *fresh* samples only, their weights renormalised (time_dependent: e_ik =
// S^-1 M_ik eps_k, averaged over steps with weights (N - i)).  Reused elites are left out of this
// estimate because each sits next to the new mean with a large weight and would shrink C towards
// zero; they do count in the mean.  Then C <- (1 - lr) C + lr C_samples, with its eigenvalues (or
// diagonal, with covariance_diagonal_only) bounded to [min_ratio, max_ratio]^2 initial_stddev^2.
// With covariance_per_group (grouped episodic problems), each active group g adapts its own block
// from its own weights P_g over the fresh samples, C_gg <- (1 - lr) C_gg + lr sum_k P_gk e_kg e_kg^T
// / sum_k P_gk, bounded per block, and the blocks between groups are zero: a group's exploration
// follows what its own cost rewards (the gains' torque and energy, not the WCPG's speed), and a
// held or finished group keeps its block.
//
// Parameter groups (episodic mode; Pontón et al. 2014 learn the WCPG and the GAIN parameters
// together but with different costs, and explore the WCPG set during the first 25 updates only).
// Pi2Problem::group_of splits theta into G groups; a rollout reports one cost per group
// (Pi2RolloutCost::group_costs) and the mean of group g moves by sum_k P_gk eps_k restricted to
// the group, with P_g the weights of group g's costs (control cost added to each).  A group
// whose schedule has ended (update >= group_active_updates[g]) is held at its mean: its noise is
// zero, reused elites take the mean's values there, and its mean no longer moves.  Covariance
// adaptation, the summary's costs and weights and the ranking for reuse use the total `cost`;
// so where a group's own cost conflicts with the total (rather than being a part of it, as the
// WCPG cost is of the trot's total), elites that are best in total keep pulling that group:
// use reused = 0 there.  A group in Pi2Problem::group_held is held from the start (what is learned
// with it is then the effect of the other groups alone).
//
// Failed rollouts.  A cost that is NaN or +/-inf gets weight exactly 0; a diverged or fallen
// rollout should still be reported with a large finite cost where possible.  If every rollout of
// an update failed, the mean and covariance are kept.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lib/config.h"
#include "lib/json.h"

namespace gaitlab {

/// Options of Pi2Optimizer.  Tuning guide:
///  * Progress stalls early with a cost still high -> exploration too small: raise initial_stddev
///    (or the problem's scales), or noise_floor; with adaptation, covariance_min_stddev_ratio.
///  * The learning curve is very noisy / mean jumps around -> eliteness too high or K too small:
///    h = 10 gives an effective sample size of only ~2 of 10; try h = 5 or 20 rollouts.
///  * Converges, but to a visibly sub-optimal point -> decay too fast; raise noise_decay towards
///    0.99 or use covariance_adaptation.
///  * Curved valleys / strongly coupled parameters -> covariance_adaptation = true.
///  * With adaptation the exploration collapses before the optimum -> covariance_learning_rate
///    too high for the number of fresh samples (rollouts - reused): with h = 10 their effective
///    number is ~2, so an estimate of rank ~2 replaces a fraction lr of C per update.  0.2 is
///    safe for K = 10 with 5 reused; 0.5 needs ~10 fresh samples.  Fewer reused samples (or 0)
///    also converge faster per update under adaptation.
///  * Noisy rollouts (contact, random terrain) -> keep reevaluate_reused = true.
struct Pi2Options {
  // Each field's documentation is its VisitFields string (one place; ConfigSet::Describe lists them).
  std::string mode = "episodic";
  int rollouts = 10;
  int reused = 5;
  bool reevaluate_reused = true;
  int updates = 50;
  double eliteness = 10.0;
  int seed = 0;
  double initial_stddev = 1.0;
  std::string noise_schedule = "geometric";
  double noise_decay = 0.95;
  double noise_floor = 0.1;
  bool covariance_adaptation = false;
  double covariance_learning_rate = 0.2;
  bool covariance_diagonal_only = false;
  bool covariance_per_group = false;
  double covariance_min_stddev_ratio = 0.01;
  double covariance_max_stddev_ratio = 3.0;
  std::string bound_handling = "reflect";
  double control_cost_weight = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("mode", mode, "\"episodic\" (PI^BB, one cost per rollout) or \"time_dependent\" (PI2)");
    v("rollouts", rollouts, "K: samples per update, reused ones included");
    v("reused", reused, "best samples of the previous update carried over, at most rollouts/2");
    v("reevaluate_reused", reevaluate_reused, "evaluate reused samples again (else reuse stored costs)");
    v("updates", updates, "number of updates Optimize() runs; horizon of the linear schedule");
    v("eliteness", eliteness, "h of the weights exp(-h (J - min)/(max - min)) (dimensionless); larger = greedier");
    v("seed", seed, "random seed, >= 0; samples depend only on (seed, update, rollout)");
    v("initial_stddev", initial_stddev, "exploration std at update 0 (units of the problem's scales)");
    v("noise_schedule", noise_schedule, "without adaptation: \"constant\", \"geometric\" or \"linear\"");
    v("noise_decay", noise_decay, "geometric schedule: std_u = initial_stddev * noise_decay^u, in (0, 1]");
    v("noise_floor", noise_floor, "lowest std of the schedule, as a fraction of initial_stddev, in (0, 1]");
    v("covariance_adaptation", covariance_adaptation, "PI2-CMA: adapt Sigma from the weighted samples (schedule unused)");
    v("covariance_learning_rate", covariance_learning_rate, "C <- (1 - lr) C + lr C_samples, lr in (0, 1]");
    v("covariance_diagonal_only", covariance_diagonal_only, "adapt variances only (no correlations)");
    v("covariance_per_group", covariance_per_group,
      "grouped problems: adapt each group's block of Sigma from that group's own weights; Sigma is block-diagonal");
    v("covariance_min_stddev_ratio", covariance_min_stddev_ratio,
      "lower bound of the adapted std along any axis, times initial_stddev");
    v("covariance_max_stddev_ratio", covariance_max_stddev_ratio,
      "upper bound of the adapted std along any axis, times initial_stddev");
    v("bound_handling", bound_handling, "samples outside [lower, upper] are \"reflect\"ed or \"clip\"ped");
    v("control_cost_weight", control_cost_weight,
      "w of the control cost 1/2 theta^T R theta with R = w diag(1/scale^2)");
  }

  /// True when every field is in range; otherwise false and *why names the field.
  bool IsValid(std::string* why) const;
};

/// What is optimised: the start point, its units and its box.
struct Pi2Problem {
  Eigen::VectorXd initial_mean;        ///< theta_0 (n parameters, their own units)
  Eigen::VectorXd scale;               ///< one exploration unit per parameter (> 0); empty = all 1
  Eigen::VectorXd lower;               ///< lower bounds (-inf allowed); empty = unbounded
  Eigen::VectorXd upper;               ///< upper bounds (+inf allowed); empty = unbounded
  std::vector<int> block_sizes;        ///< time_dependent: consecutive blocks with their own M (one per DOF); empty = one
  std::vector<std::string> names;      ///< optional parameter names, used in error messages
  /// Episodic mode: parameter groups with their own cost and schedule (see "Parameter groups"
  /// above).  group_of[j] is the group of parameter j (0 ... G-1); empty = one group.
  std::vector<int> group_of;
  /// Per group: it is explored and updated in updates [0, active_updates[g]) only, then frozen at
  /// its mean (<= 0: always active).  Empty = all groups always active.
  std::vector<int> group_active_updates;
  /// Per group: held at its initial mean for the whole run (never explored nor updated, as a
  /// group whose schedule ends at update 0); at least one group must be free.  Empty = none held.
  std::vector<bool> group_held;
  /// Per group: explored and updated from this update on, its exploration schedule counting from
  /// there (std at update u = the schedule's at u - first); before it the group sits at its mean.
  /// Empty = every group from update 0.
  std::vector<int> group_first_update;
  /// Number of groups (1 + the largest group_of entry; 1 when group_of is empty).
  int num_groups() const;
};

/// Fills a problem's defaults (scale 1, unbounded, one block) and checks it; throws Error naming
/// the parameter or field.  `groups_allowed`: more than one group is accepted (episodic updates).
void CompleteProblem(Pi2Problem* problem, bool groups_allowed = true);
/// Whether group g is explored and updated at update u (its schedule, and not held).
bool GroupActive(const Pi2Problem& problem, int group, int update);
/// Folds x back into the problem's box: "reflect" at the bounds or "clip" onto them.
void ApplyBounds(const Pi2Problem& problem, const std::string& mode, Eigen::VectorXd* x);
/// The problem as JSON (infinite bounds as "inf"/"-inf") and back; FromJson names bad keys
/// under `where`.  The result of ProblemFromJson still needs CompleteProblem.
Json ProblemToJson(const Pi2Problem& problem);
/// Checks an optimiser state's header: a JSON object with this "format" and "version" 1.
void RequireStateHeader(const Json& state, const std::string& where, const std::string& format);
Pi2Problem ProblemFromJson(const Json& json, const std::string& where);

/// One rollout's outcome, as the caller hands it back.
struct Pi2RolloutCost {
  double cost = 0.0;              ///< episodic: total cost J_k of the rollout (ranks the rollouts for reuse)
  Eigen::VectorXd group_costs;    ///< episodic, grouped problems: cost that weights group g's update; empty = `cost` for all
  Eigen::VectorXd step_costs;     ///< time_dependent: immediate cost q_i of each of the N steps
  double terminal_cost = 0.0;     ///< time_dependent: terminal cost phi_N
  Eigen::MatrixXd activations;    ///< time_dependent: N x n, row i = basis vector g_i (theta-linear policy)

  static Pi2RolloutCost Episodic(double cost);
  static Pi2RolloutCost TimeDependent(Eigen::VectorXd step_costs, double terminal_cost,
                                      Eigen::MatrixXd activations);
};

/// One parameter sample of the pending update.
struct Pi2Sample {
  Eigen::VectorXd theta;         ///< the parameters to evaluate (inside the bounds)
  int update = 0;                ///< update it belongs to
  int rollout = 0;               ///< its slot k in that update
  bool reused = false;           ///< carried over from the previous update's best
  int origin_update = 0;         ///< update in which it was drawn
  int origin_rollout = 0;        ///< slot in which it was drawn
  bool needs_evaluation = true;  ///< false only for reused samples when !reevaluate_reused
};

/// What one update did.
struct Pi2UpdateSummary {
  int update = 0;                   ///< index of this update (0 for the first)
  std::vector<double> costs;        ///< per rollout: J_k (+ control cost) or cost-to-go S_0,k
  std::vector<double> weights;      ///< per rollout: P_k (episodic) or P_0,k (time_dependent)
  Eigen::MatrixXd step_weights;     ///< time_dependent: N x K weights P_i,k; empty otherwise
  double effective_sample_size = 0;  ///< 1 / sum_k weights_k^2 (K for equal weights)
  int best_rollout = -1;            ///< slot of the lowest finite cost (-1 if none)
  double best_cost = 0;             ///< its cost
  int reused_rollouts = 0;          ///< slots filled by reused samples
  int evaluated_rollouts = 0;       ///< slots the caller evaluated
  int failed_rollouts = 0;          ///< slots with a non-finite cost
  Eigen::VectorXd mean_before;      ///< mean the samples were drawn around
  Eigen::VectorXd mean;             ///< new mean
  Eigen::MatrixXd covariance_before;  ///< Sigma the fresh samples were drawn with (parameter units)
  Eigen::MatrixXd covariance;       ///< Sigma of the next update (parameter units)
  double stddev = 0;                ///< RMS exploration std of the next update, scaled units

  /// One line: update, best cost, ESS, stddev.
  std::string BriefReport() const;
};

/// Context of one rollout evaluation in Optimize().
struct Pi2RolloutInfo {
  int update = 0;   ///< update index
  int rollout = 0;  ///< slot k
  int thread = 0;   ///< worker thread in [0, threads): index of a per-thread workspace
};

/// Evaluates one sample; called concurrently from several threads.  Must depend on (theta,
/// update, rollout) only -- never on the thread or on shared mutable state -- for results to be
/// independent of the thread count.  May throw; Optimize rethrows the lowest slot's exception.
using Pi2CostFunction =
    std::function<Pi2RolloutCost(const Eigen::VectorXd& theta, const Pi2RolloutInfo& info)>;
/// The ask/evaluate/tell interface of the learner's black-box optimisers: PI2 (with or without
/// covariance adaptation, here) and CMA-ES (learn/cmaes.h).  Both take the same problem, hand out
/// the same samples and take the same rollout results, so the learner and its checkpoints work
/// with either; OptimizerFromJson (learn/cmaes.h) restores either from its ToJson().
class EpisodicOptimizer {
 public:
  virtual ~EpisodicOptimizer() = default;
  /// Number of updates done, i.e. the index of the pending update.
  virtual int update() const = 0;
  /// All updates done.
  virtual bool done() const = 0;
  /// Current mean (the policy to use).
  virtual const Eigen::VectorXd& mean() const = 0;
  /// The samples of the pending update, a pure function of (state, seed, update, rollout).
  virtual const std::vector<Pi2Sample>& Samples() const = 0;
  /// Consumes one result per sample (episodic: `cost` ranks them) and moves to the next update.
  virtual Pi2UpdateSummary Update(const std::vector<Pi2RolloutCost>& results) = 0;
  /// The complete state between two updates; OptimizerFromJson restores it bit-exactly.
  virtual Json ToJson() const = 0;
  virtual std::unique_ptr<EpisodicOptimizer> Clone() const = 0;
};

class Pi2Optimizer;
using Pi2UpdateCallback = std::function<void(const Pi2Optimizer&, const Pi2UpdateSummary&)>;

class Pi2Optimizer final : public EpisodicOptimizer {
 public:
  /// Throws Error naming the field if the options or the problem are invalid.
  Pi2Optimizer(Pi2Problem problem, Pi2Options options);

  const Pi2Options& options() const { return options_; }
  /// The problem with its defaults filled in (scale, bounds, blocks all of size n).
  const Pi2Problem& problem() const { return problem_; }
  int dimension() const { return static_cast<int>(mean_.size()); }
  /// Number of updates done, i.e. the index of the pending update.
  int update() const override { return update_; }
  /// update() >= options().updates.
  bool done() const override { return update_ >= options_.updates; }
  /// Current mean (the policy to use).
  const Eigen::VectorXd& mean() const override { return mean_; }
  /// Exploration covariance of the pending update, parameter units: S C S.
  Eigen::MatrixXd Covariance() const;
  /// The same in scaled units (C).
  const Eigen::MatrixXd& ScaledCovariance() const { return scaled_cov_; }

  /// The K samples of the pending update: reused ones first, then fresh ones, whose noise is
  /// drawn from RandomStream(seed, 1, update, rollout).
  const std::vector<Pi2Sample>& Samples() const override { return samples_; }

  /// Consumes one result per sample of Samples() (entries whose sample has
  /// needs_evaluation == false are ignored) and moves to the next update.
  /// Throws Error if a result has the wrong shape (size, step count, basis columns).
  Pi2UpdateSummary Update(const std::vector<Pi2RolloutCost>& results) override;

  /// Runs updates until done(): evaluates the samples of each update on `threads` std::threads
  /// (0 = one per core) and calls `on_update` after each.  Results are bit-identical for any
  /// thread count as long as `cost` is a function of its arguments only.
  std::vector<Pi2UpdateSummary> Optimize(const Pi2CostFunction& cost, int threads,
                                         const Pi2UpdateCallback& on_update = nullptr);

  /// The complete state between two updates (options, problem, update, mean, covariance,
  /// reused samples).  Doubles are written so that they read back bit-exactly.
  Json ToJson() const override;
  /// Restores ToJson()'s output; throws Error naming the missing or bad key.
  static Pi2Optimizer FromJson(const Json& state);
  std::unique_ptr<EpisodicOptimizer> Clone() const override { return std::make_unique<Pi2Optimizer>(*this); }

 private:
  struct Elite {
    Eigen::VectorXd theta;
    int origin_update = 0;
    int origin_rollout = 0;
    bool has_result = false;
    Pi2RolloutCost result;
  };
  // What one update's results say: the mean's move, the covariance estimate, costs and weights.
  struct Step {
    Step(int n, int k)
        : delta(Eigen::VectorXd::Zero(n)), cov_samples(Eigen::MatrixXd::Zero(n, n)), costs(k), weights(k) {}
    Eigen::VectorXd delta;        // move of the mean, parameter units
    Eigen::MatrixXd cov_samples;  // weighted sum of e e^T of the fresh samples, scaled units
    double cov_weight = 0.0;      // sum of the weights in cov_samples
    Eigen::VectorXd group_cov_weight;  // covariance_per_group: per group, the sum of its weights in its block (0: not adapted)
    Eigen::VectorXd costs, weights;  // per slot, as the summary reports them
    Eigen::MatrixXd step_weights;    // time_dependent: N x K
  };
  Pi2Optimizer() = default;
  void Init();
  void PrepareSamples();
  std::vector<const Pi2RolloutCost*> SlotResults(const std::vector<Pi2RolloutCost>& results) const;
  int StepCount(const std::vector<const Pi2RolloutCost*>& res) const;
  Step EpisodicStep(const std::vector<const Pi2RolloutCost*>& res, const std::vector<Eigen::VectorXd>& eps) const;
  void ProjectedNoise(const std::vector<const Pi2RolloutCost*>& res, const std::vector<Eigen::VectorXd>& eps,
                      int n_steps, std::vector<Eigen::MatrixXd>* projected, Eigen::MatrixXd* cost_to_go) const;
  Step TimeDependentStep(const std::vector<const Pi2RolloutCost*>& res, const std::vector<Eigen::VectorXd>& eps,
                         int n_steps) const;
  void ApplyStep(Step* step);
  void CountRollouts(const Eigen::VectorXd& costs, Pi2UpdateSummary* sum) const;
  void KeepElites(const Eigen::VectorXd& costs, const std::vector<const Pi2RolloutCost*>& res);
  Eigen::VectorXd ControlCostDiagonal() const;
  double ScheduleStddev(int update) const;
  bool GroupActive(int group, int update) const;
  int GroupOf(int parameter) const;
  /// The parameters of `group` (or, with complement, those of every other group), in order.
  std::vector<int> GroupIndices(int group, bool complement = false) const;

  Pi2Options options_;
  Pi2Problem problem_;
  int update_ = 0;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd scaled_cov_;  // C: Sigma = S C S
  std::vector<Elite> elites_;
  std::vector<Pi2Sample> samples_;
};

// ---- The pieces of the update, exposed for tests and for callers that build their own loop.

/// PI2 weights: exp(-h (J_k - min J)/(max J - min J)), normalised to sum 1.  Non-finite costs get
/// weight 0; costs equal to within rounding noise give equal weights; all non-finite gives all 0.
/// Invariant to J -> a J + b for a > 0.
Eigen::VectorXd Pi2Weights(const Eigen::VectorXd& costs, double eliteness);

/// 1 / sum w_k^2 of normalised weights (0 if they are all 0).
double EffectiveSampleSize(const Eigen::VectorXd& weights);

/// Projection M = Rinv g g^T / (g^T Rinv g): rank 1, M^2 = M, M Rinv g = Rinv g, g^T M = g^T.
/// Zero when g^T Rinv g is ~0 (no basis active).
Eigen::MatrixXd Pi2Projection(const Eigen::VectorXd& g, const Eigen::MatrixXd& r_inverse);

/// Temporal averaging of per-step updates (N x n): parameter j gets
/// sum_i (N - i) |a_ij| u_ij / sum_i (N - i) |a_ij|, or 0 where its basis is never active.
Eigen::VectorXd Pi2TemporalAverage(const Eigen::MatrixXd& step_updates,
                                   const Eigen::MatrixXd& activations);

}  // namespace gaitlab
