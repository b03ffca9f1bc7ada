// Learning a trot policy at one speed with PI2 (Pontón et al. 2014 §III-IV): the WCPG set and
// the GAIN set explored together on the simulated robot, the WCPG set only during the first
// `wcpg_updates` updates, each set weighted by its own cost (learn/trot_cost.h).
//
// The parameter vector (TrotParameterSpace): H, L, d, f, V, then GainPolicy::Flatten() (6N
// Von Mises weights of KP/KD per joint group, kp_roll, kd_roll, kp_pitch, kd_pitch).  Every other
// field of the policy (oscillator constants, gait pattern) is held at the initial policy's value.
// Scales (one unit of exploration) and bounds, from the initial value x0 of each parameter:
//   H  scale wcpg_scale*H0,              bounds [0.4 H0, 2 H0]
//   L  scale max(0.02 m, wcpg_scale*L0), bounds [0, 2 L0 + 0.1 m]
//   d  scale 0.03,                        bounds [0.25, 0.75]
//   f  scale wcpg_scale*f0,              bounds [0.5 f0, 1.6 f0]
//   V  scale max(0.05 m/s, wcpg_scale*V0), bounds [0, 2 V0 + 0.3 m/s]
//   gains scale gain_scale*x0,           bounds [0.1 x0, 3 x0]
// With initial_stddev 1 the first update explores 10% of each initial value (defaults); the
// geometric decay (0.95 per update, floor 0.2) brings that to 2.8% at update 25 and 2% from 32 on.
//
// A rollout is RunTrot over `episode` seconds from a start perturbed by a seed that is a function
// of (seed, update, rollout) only; its cost is measured after `settle` seconds (the start-up ramp
// of the controller is 1 s).  The noiseless cost (the learning curve) is the mean policy's rollout
// from the unperturbed start, evaluated in the same parallel batch as each update's samples.
//
// Checkpoints.  After every update DIR/checkpoint.json is rewritten atomically with everything the
// run needs to continue (the PI2 state, the frozen cost weights, the learning curve and the
// impedance snapshots).  `Run(resume = true)` continues from it and ends with exactly the result
// of an uninterrupted run: every rollout depends only on (parameters, seed, update, rollout), the
// PI2 state round-trips bit-exactly, and ParallelFor keeps the results independent of the thread
// count.  A run killed at any moment loses at most the update in progress.
//
// Tuning guide: the cost barely moves -> raise initial_stddev (or the scales); the curve is noisy
// or gets worse late -> lower the noise floor or raise the rollouts; many falls in the first
// updates -> lower initial_stddev; a speed the initial policy cannot hold (falls) -> start from a
// policy learned at a neighbouring speed (`--params`; `gaitlab table` does that itself,
// learn/table_job.h WarmStartPolicy).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gait/trot_policy.h"
#include "gait/trot_sim.h"
#include "learn/cmaes.h"
#include "learn/pi2.h"
#include "learn/stress.h"
#include "learn/trot_cost.h"
#include "plant/params.h"

namespace gaitlab {

/// One row of the learning curve: the mean policy after `update` updates, noiseless.
struct LearningCurveRow {
  int update = 0;
  TrotCost cost;
  double mean_speed = 0, cot = 0;
  double best_rollout_cost = 0, effective_sample_size = 0, stddev = 0;
  int failed_rollouts = 0;
  double wall_time = 0;  ///< s since the start of the run (summed over resumed sessions)
};

/// What a LearnCallback asks of the run (as Ceres' CallbackReturnType).
enum class LearnCallbackReturn { kContinue, kStop };
/// Called after every update, once its checkpoint is written, with its learning-curve row.
/// kStop ends Run() there (LearnResult::stopped); the checkpoint lets a later Run(resume) go on.
/// May throw: the error leaves Run() as it is, after the checkpoint.
using LearnCallback = std::function<LearnCallbackReturn(const LearningCurveRow&)>;

/// How `gaitlab learn` learns (config group "learn").  Each field's documentation is its
/// VisitFields string (one place; ConfigSet::Describe lists them).  The PI2 options come from
/// here through ToPi2Options(), the one mapping, and IsValid() checks them through
/// Pi2Options::IsValid, so every value it accepts also works in TrotLearner::Run.
struct LearnOptions {
  double speed = 1.0;
  int updates = 50;
  int rollouts = 10;
  int reused = -1;
  int wcpg_updates = 25;
  std::string groups = "wcpg,gains";
  std::string optimizer = "pi2";
  int gain_start = 0;
  double episode = 6.0;
  double settle = 2.0;
  double eliteness = 10.0;
  double initial_stddev = 1.0;
  double noise_decay = 0.95;
  double noise_floor = 0.2;
  double wcpg_scale = 0.1;
  double gain_scale = 0.1;
  double fall_penalty = 10.0;
  double start_noise = 0.01;
  int seed = 1;
  int snapshot_every = 10;
  double validate = 20.0;
  std::string randomize;
  bool randomize_shared = false;
  int randomize_draws = 1;
  bool randomize_undisturbed = false;
  /// Not a parameter (not in the config group, nor in the checkpoint's settings): called in
  /// order after every update; the run stops after the update at which one returns kStop.
  std::vector<LearnCallback> callbacks;

  template <class V>
  void VisitFields(V& v) {
    v("speed", speed, "m/s, target speed of the policy");
    v("updates", updates, "PI2 updates");
    v("rollouts", rollouts, "rollouts per update, reused ones included");
    v("reused", reused, "best rollouts carried into the next update, at most rollouts/2 (-1: rollouts/2)");
    v("wcpg_updates", wcpg_updates, "the WCPG set is explored only in the first this-many updates");
    v("optimizer", optimizer,
      "pi2 (PI^BB with the decay schedule), pi2_cma (PI2 with covariance adaptation), pi2_cma_groups (the same, "
      "each group's covariance block adapted from its own cost's weights) or cmaes (CMA-ES, "
      "learn/cmaes.h: ranks by the total cost, no reuse; noise_decay/floor, eliteness, reused unused)");
    v("gain_start", gain_start,
      "the GAIN set is explored from this update on, its noise schedule starting there (0: from the start, "
      "with the WCPG set; e.g. wcpg_updates for WCPG first, then the gains with updates - gain_start of their own)");
    v("groups", groups, "parameter groups learned, a comma list of wcpg, gains; the others are held at the initial policy");
    v("episode", episode, "s, simulated time of one rollout");
    v("settle", settle, "s, the cost is measured after this");
    v("eliteness", eliteness, "h of the PI2 weights exp(-h (J - min)/(max - min))");
    v("initial_stddev", initial_stddev, "exploration std at update 0, in units of the scales");
    v("noise_decay", noise_decay, "geometric decay of the exploration std per update");
    v("noise_floor", noise_floor, "lowest exploration std, fraction of initial_stddev");
    v("wcpg_scale", wcpg_scale, "exploration unit of the WCPG set, fraction of the initial value");
    v("gain_scale", gain_scale, "exploration unit of each gain, fraction of its initial value");
    v("fall_penalty", fall_penalty, "a fall costs this many times the initial total cost");
    v("start_noise", start_noise, "rad, joint perturbation of each rollout's start");
    v("seed", seed, "random seed of the exploration and the start perturbations");
    v("snapshot_every", snapshot_every, "impedance profiles kept every this-many updates");
    v("validate", validate, "s, final check runs of the learned and the initial policy (0: none)");
    v("randomize", randomize,
      "disturbances of each exploration rollout, drawn from (seed, update, rollout): name=lo:hi,... over the "
      "gaitlab stress scenarios (e.g. push_lateral=-40:40,roughness=0:0.01); the noiseless rollout stays undisturbed");
    v("randomize_shared", randomize_shared,
      "every exploration rollout of one update meets the same disturbance draw, from (seed, update): common "
      "random numbers, so the rollouts' costs differ by their parameters rather than by their draws (start "
      "perturbations stay per rollout)");
    v("randomize_draws", randomize_draws,
      "disturbance draws per exploration rollout (with learn.randomize): the rollout's cost is the mean of this "
      "many runs of its parameters, each under its own draw from (seed, update, rollout, draw) and the "
      "rollout's start perturbation; 1 = one run (shared by every rollout with learn.randomize_shared)");
    v("randomize_undisturbed", randomize_undisturbed,
      "draw 0 of every exploration rollout is undisturbed (needs learn.randomize_draws >= 2): the rollout's cost "
      "is then the mean of its undisturbed run and of randomize_draws - 1 disturbed ones");
  }
  /// True when every field is in range; otherwise false and *why names the field as learn.<field>.
  bool IsValid(std::string* why) const;
  /// Whether `groups` names this group of TrotParameterSpace (kWcpgGroup, kGainGroup).
  bool Learns(int group) const;
  /// `reused` with -1 resolved to rollouts/2.
  int Reused() const { return reused < 0 ? rollouts / 2 : reused; }
  /// The PI2 options of the run: episodic, geometric schedule, reused samples re-evaluated, and
  /// rollouts, reused, updates, eliteness, seed, initial_stddev, noise_decay, noise_floor from here.
  Pi2Options ToPi2Options() const;
  /// The CMA-ES options of the run (learn.optimizer = cmaes): rollouts, updates, seed, initial_stddev.
  CmaEsOptions ToCmaEsOptions() const;
  /// The settle time `gaitlab learn` uses for an episode when learn.settle is not given: the
  /// default 2 s, shortened to 2/3 of the episode for episodes under 3 s so that the cost is always
  /// measured over at least the last third (the default episode of 6 s keeps 2 s).
  static double DefaultSettle(double episode);
};

/// The learned parameters as one vector, with scales, bounds and groups (0 = WCPG, 1 = GAIN).
struct TrotParameterSpace {
  TrotPolicy base;  ///< the initial policy: fields that are not learned come from here
  std::vector<std::string> names;
  Eigen::VectorXd initial, scale, lower, upper;
  std::vector<int> group_of;
  static constexpr int kWcpgGroup = 0, kGainGroup = 1, kNumWcpg = 5;

  static TrotParameterSpace ForPolicy(const TrotPolicy& initial, const LearnOptions& options);
  Eigen::VectorXd ToVector(const TrotPolicy& p) const;
  TrotPolicy ToPolicy(const Eigen::VectorXd& theta) const;
  /// 1/2 theta_g^T R theta_g over the GAIN set, R = diag(1 / initial^2).
  double ControlCost(const Eigen::VectorXd& theta) const;
  int size() const { return static_cast<int>(initial.size()); }
};

/// What Run() produced (also written to DIR).
struct LearnResult {
  TrotPolicy policy;
  std::vector<LearningCurveRow> curve;          ///< updates 0 ... updates
  std::map<int, Eigen::VectorXd> snapshots;     ///< update -> parameter vector
  TrotCostWeights weights;
  TrotSummary learned_validation, initial_validation;  ///< `validate` s runs (empty if skipped)
  double rollouts_per_second = 0;               ///< this session's
  int resumed_from = -1;                        ///< update the run resumed at (-1: fresh)
  bool stopped = false;  ///< a callback stopped the run: curve and snapshots end there, no validation
};

class LearnProgress;  // the progress bar of a run (trot_learner.cpp)
struct LearnRunState; // a run between two updates: optimizer, cost weights, curve, snapshots (trot_learner.cpp)

class TrotLearner {
 public:
  /// Throws Error naming the field if an option is invalid or the initial policy is not valid.
  TrotLearner(std::shared_ptr<const RobotModel> model, PlantParams plant, TrotParams trot, TrotPolicy initial,
              LearnOptions options);

  /// Learns into `out_dir` (created and locked against other runs with DirLock for the duration).
  /// With `resume`, continues from out_dir/checkpoint.json (an error if it was written with other
  /// settings, naming the first difference); without it, an existing checkpoint there is an error
  /// (no finished work is overwritten).  Temporaries of an interrupted checkpoint write are
  /// removed first.  `threads` 0 = one per core.  `progress`: a bar with the current cost and an
  /// ETA on stderr.  LearnOptions::callbacks are called after every update.
  LearnResult Run(const std::string& out_dir, bool resume, int threads, bool progress = true) const;

  /// Cost of one rollout of `theta`.  `start_seed`: 0 = exact start, else the start perturbation's
  /// seed; `disturbance_seed`: 0 = undisturbed, else the seed of learn.randomize's draw.
  TrotCost Rollout(const Eigen::VectorXd& theta, uint64_t start_seed, const TrotCostWeights& w,
                   const TrotCostTerms* fallback, TrotSummary* summary = nullptr,
                   uint64_t disturbance_seed = 0) const;
  /// The seeds of exploration rollout `rollout` of update `update`: its start perturbation's,
  /// distinct for every (learn.seed, update, rollout), and its disturbance draw's, the same
  /// except with learn.randomize_shared, where every rollout of an update shares rollout 0's.
  /// `draw` (0 ... learn.randomize_draws - 1) picks one of a rollout's draws; draw 0 is the one
  /// a single-draw run uses (0, undisturbed, with learn.randomize_undisturbed), every other draw
  /// has a seed of its own.
  uint64_t StartSeed(int update, int rollout) const;
  uint64_t DisturbanceSeed(int update, int rollout, int draw = 0) const;

  const TrotParameterSpace& space() const { return space_; }
  /// The optimisation problem Run() hands its optimiser: the space's mean, scales, bounds and
  /// groups, with learn.wcpg_updates, learn.groups and learn.gain_start applied.
  Pi2Problem Problem() const;
  /// The validation run of `policy` as Run() makes it (`validate` s from an exact start, or
  /// `duration` s when that is > 0), with an observer (e.g. a replay recorder): the same run, so
  /// the same figures, as the result's.
  TrotSummary ValidationRun(const TrotPolicy& policy, const TrotObserver& observer = {}, double duration = -1) const;
  std::shared_ptr<const RobotModel> model() const { return model_; }
  const PlantParams& plant() const { return plant_; }
  const LearnOptions& options() const { return options_; }
  /// Everything that must match for a resume, as JSON.
  Json Config() const;

 private:
  // One batch and update; returns the learning-curve rows it completed (none, its own, or the one
  // it deferred the batch before and its own).
  std::vector<LearningCurveRow> RunUpdate(LearnRunState* state, int threads, LearnProgress* progress) const;
  void Validate(int threads, LearnResult* result) const;

  std::shared_ptr<const RobotModel> model_;
  PlantParams plant_;
  TrotParams trot_;
  TrotPolicy initial_;
  LearnOptions options_;
  TrotParameterSpace space_;
  Randomization randomization_;  ///< learn.randomize, parsed
  double hip_height_ = 0;        ///< m, for the disturbances' ranges (when randomised)
};

/// learn.json's "validation": the `options.validate` s runs of the learned and the initial policy
/// (fell, mean_speed, speed_error, cot, pitch_roll_var, max_roll, max_pitch, sim_time each).
Json ValidationJson(const LearnResult& r, const LearnOptions& options);

/// The files of a finished run: policy.json, learning_curve.csv, impedance.csv, learn.json and,
/// if gnuplot is installed, learning_curve.png and impedance.png.  Returns the PNGs written.
std::vector<std::string> WriteLearnOutputs(const std::string& out_dir, const LearnResult& r,
                                           const TrotParameterSpace& space, const LearnOptions& options,
                                           const std::string& robot_name);

/// KP/KD of every joint group over the phase, `samples` points in [0, 2 pi].
struct ImpedanceProfile {
  std::vector<double> phase;
  std::array<std::vector<double>, kNumJointGroups> kp, kd;
};
ImpedanceProfile SampleImpedance(const GainPolicy& g, int samples = 101);
/// Mean KP of each joint group over stance [0, 2 pi d) and over swing [2 pi d, 2 pi).
struct StanceSwingStiffness {
  std::array<double, kNumJointGroups> stance{}, swing{};
};
StanceSwingStiffness MeanStiffness(const GainPolicy& g, double duty);

}  // namespace gaitlab
