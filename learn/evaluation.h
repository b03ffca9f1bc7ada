// Evaluation of trot policies at given speeds on the paper's cost (learn/trot_cost.h): every
// candidate runs the same episode from the same (unperturbed) start, and the cost weights at each
// speed are normalised on the RCF default policy's run there, exactly as the learner normalises
// on its initial policy: the RCF default therefore scores 6 (six terms of 1) at every speed that
// it trots without a fall, and a lower total is better.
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

struct EvaluationOptions {
  double duration = 20.0;   ///< s per run
  double settle = 2.0;      ///< s, the cost is measured after this
  double fall_penalty = 10; ///< as LearnOptions::fall_penalty
  int threads = 0;          ///< 0 = one per core
};

/// Runs every candidate at its speed (all runs in parallel; results in input order).  The first
/// candidate of each speed must be the RCF default (label "rcf"): it sets the weights.  The
/// control cost is 1/2 sum (g / g_rcf)^2 over the GAIN set, as in the learner.
std::vector<EvaluationResult> EvaluatePolicies(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                                               const TrotParams& trot, const std::vector<double>& speeds,
                                               const std::vector<std::vector<EvaluationCandidate>>& candidates,
                                               const EvaluationOptions& options);

Json ToJson(const EvaluationResult& r);

}  // namespace gaitlab
