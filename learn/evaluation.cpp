#include "learn/evaluation.h"

#include <cmath>

#include "lib/parallel.h"

namespace gaitlab {

std::vector<EvaluationResult> EvaluatePolicies(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                                               const TrotParams& trot, const std::vector<double>& speeds,
                                               const std::vector<std::vector<EvaluationCandidate>>& candidates,
                                               const EvaluationOptions& o) {
  Require(speeds.size() == candidates.size(), "EvaluatePolicies: one candidate list per speed");
  Require(o.duration > o.settle && o.settle >= 0, "EvaluatePolicies: duration must exceed settle");
  struct Job {
    int speed_index;
    const EvaluationCandidate* candidate;
  };
  std::vector<Job> jobs;
  for (size_t i = 0; i < speeds.size(); ++i) {
    Require(!candidates[i].empty() && candidates[i][0].label == "rcf",
            "EvaluatePolicies: the first candidate at each speed must be the RCF default (label \"rcf\")");
    for (const EvaluationCandidate& c : candidates[i]) jobs.push_back({static_cast<int>(i), &c});
  }
  std::vector<EvaluationResult> out(jobs.size());
  ParallelFor(static_cast<int>(jobs.size()), o.threads, [&](int k, int) {
    const Job& j = jobs[k];
    TrotRunOptions ro;
    ro.duration = o.duration;
    ro.settle_time = o.settle;
    ro.target_speed = speeds[j.speed_index];
    EvaluationResult& r = out[k];
    r.label = j.candidate->label;
    r.speed = speeds[j.speed_index];
    r.summary = RunTrot(model, plant, j.candidate->policy, trot, ro);
  });
  // Weights per speed from the RCF run; control cost relative to the RCF gains.
  size_t k = 0;
  for (size_t i = 0; i < speeds.size(); ++i) {
    const std::vector<double> g0 = candidates[i][0].policy.gains.Flatten();
    auto control = [&g0](const TrotPolicy& p) { return GainControlCost(p.gains.Flatten(), g0); };
    TrotCostTerms rcf = TermsFromSummary(out[k].summary, speeds[i], o.duration, o.settle);
    rcf.control = control(candidates[i][0].policy);
    Require(!rcf.fell, "EvaluatePolicies: the RCF default falls at " + std::to_string(speeds[i]) +
                           " m/s, so it cannot normalise the cost there");
    const TrotCostWeights w = TrotCostWeights::Normalised(rcf, o.fall_penalty);
    for (const EvaluationCandidate& c : candidates[i]) {
      TrotCostTerms t = TermsFromSummary(out[k].summary, speeds[i], o.duration, o.settle, &rcf);
      t.control = control(c.policy);
      out[k].cost = WeighCost(t, w);
      ++k;
    }
  }
  return out;
}

Json ToJson(const EvaluationResult& r) {
  return Json{{"label", r.label}, {"speed", r.speed}, {"cost", ToJson(r.cost)}, {"summary", SummaryToJson(r.summary)}};
}

}  // namespace gaitlab
