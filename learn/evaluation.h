// Evaluation of trot policies at given speeds on the paper's cost (learn/trot_cost.h): every
// candidate runs the same episode from the same (unperturbed) start, and the cost weights at each
// speed are normalised on the RCF default policy's run there, exactly as the learner normalises
// on its initial policy: the RCF default therefore scores at most 6 (six terms of 1, less where
// one of its terms lies below that term's floor, TrotCostFloors: with the speed loop its speed
// error usually does) at every speed that it trots without a fall, and a lower total is better.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gait/trot_policy.h"
#include "gait/trot_sim.h"
#include "learn/trot_cost.h"
#include "plant/params.h"

namespace gaitlab {

/// One policy to evaluate at one speed.
struct EvaluationCandidate {
  std::string label;   ///< e.g. "generalised", "rcf", "nearest 1.25", "direct"
  TrotPolicy policy;
};

struct EvaluationResult {
  std::string label;
  double speed = 0;
  TrotSummary summary;
  TrotCost cost;
};

/// How each run of an evaluation goes.
struct EvaluationOptions {
  double duration = 20.0;   ///< s per run, > settle and <= kMaxEvaluationDuration
  double settle = 2.0;      ///< s, the cost is measured after this
  double fall_penalty = 10; ///< as LearnOptions::fall_penalty
  int threads = 0;          ///< 0 = one per core
};

/// Longest simulated run of an evaluation (s): an hour of trotting is far more than a cost needs
/// (20 s is the default), and keeps every step count of the run well inside an int.
constexpr double kMaxEvaluationDuration = 3600;

/// Runs every candidate at its speed (all runs in parallel; results in input order).  The first
/// candidate of each speed must be the RCF default (label "rcf"): it sets the weights.  The
/// control cost is 1/2 sum (g / g_rcf)^2 over the GAIN set, as in the learner.
std::vector<EvaluationResult> EvaluatePolicies(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                                               const TrotParams& trot, const std::vector<double>& speeds,
                                               const std::vector<std::vector<EvaluationCandidate>>& candidates,
                                               const EvaluationOptions& options);

Json ToJson(const EvaluationResult& r);

/// Index of the learned speed nearest `speed` in `learned` (m/s, ascending, not empty): the speed
/// whose policy stands in for the generalised one at `speed`.  A tie between two learned speeds
/// goes to the lower one; a speed outside the learned range takes the nearest end.  Throws Error
/// if `learned` is empty or `speed` not finite.
size_t NearestLearnedSpeed(const std::vector<double>& learned, double speed);

/// The evaluate job (gaitlab evaluate): at each speed, the RCF default, the speed model's
/// (generalised) policy, the policy learned at the nearest learned speed and, where
/// `direct`/speed_V.VV/policy.json exists, the policy learned at that very speed.
struct EvaluateJobOptions {
  std::string model_path;      ///< speed model (model.json of gaitlab table or fit)
  std::vector<double> speeds;  ///< m/s (ParseSpeedList), at least one
  std::string direct;          ///< folder of policies learned at these speeds ("": none)
  std::string out;             ///< also write the result JSON here ("": no file)
  EvaluationOptions run;       ///< duration, settle, fall penalty, threads

  /// False, naming the command-line option (--speeds, --duration, --threads), if one is out of range.
  bool IsValid(std::string* why) const;
};

/// How the generalised policy did at one speed, next to the RCF default and the direct policy.
struct EvaluationCheck {
  double speed = 0;            ///< m/s
  bool extrapolated = false;   ///< outside the model's learned range
  bool generalised_fell = false;
  double generalised_cost = 0, rcf_cost = 0;
  bool has_direct = false;     ///< a direct policy was evaluated at this speed
  double direct_cost = 0;      ///< its cost (if has_direct)
};
Json ToJson(const EvaluationCheck& c);

struct EvaluateJobSummary {
  std::vector<EvaluationResult> results;  ///< every run, speed by speed, in candidate order
  std::vector<EvaluationCheck> checks;    ///< one per speed
  /// {"model", "duration", "results", "checks"}: what --json prints and `out` holds.
  Json ToJson(const EvaluateJobOptions& options) const;
};

/// Runs the evaluate job; writes options.out if given.  Throws Error naming the option or file on
/// bad input (invalid options, an unreadable model or direct policy).
EvaluateJobSummary RunEvaluateJob(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                                  const TrotParams& trot, const EvaluateJobOptions& options);

}  // namespace gaitlab
