#include "learn/evaluation.h"

#include <cmath>
#include <cstdio>

#include "learn/speed_list.h"
#include "learn/speed_model.h"
#include "lib/error.h"
#include "lib/format.h"
#include "lib/io.h"
#include "lib/cluster.h"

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
  // The runs spread over threads and MPI ranks (lib/cluster.h).
  const std::vector<TrotSummary> runs = DistributedMap<TrotSummary>(static_cast<int>(jobs.size()), o.threads, [&](int k) {
    const Job& j = jobs[k];
    TrotRunOptions ro;
    ro.duration = o.duration;
    ro.settle_time = o.settle;
    ro.target_speed = speeds[j.speed_index];
    return RunTrot(model, plant, j.candidate->policy, trot, ro);
  });
  std::vector<EvaluationResult> out(jobs.size());
  for (size_t k = 0; k < jobs.size(); ++k) {
    out[k].label = jobs[k].candidate->label;
    out[k].speed = speeds[jobs[k].speed_index];
    out[k].summary = runs[k];
  }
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

size_t NearestLearnedSpeed(const std::vector<double>& learned, double speed) {
  Require(!learned.empty(), "NearestLearnedSpeed: no learned speeds");
  Require(std::isfinite(speed), "NearestLearnedSpeed: speed " + FormatNumber(speed) + " is not finite");
  size_t near = 0;
  for (size_t i = 1; i < learned.size(); ++i)
    if (std::abs(learned[i] - speed) < std::abs(learned[near] - speed)) near = i;
  return near;
}

bool EvaluateJobOptions::IsValid(std::string* why) const {
  if (speeds.empty()) return Fail(why, "--speeds: at least one speed");
  if (speeds.size() > static_cast<size_t>(kMaxSpeeds)) {
    return Fail(why, "--speeds: more than " + std::to_string(kMaxSpeeds) + " speeds");
  }
  if (!(std::isfinite(run.duration) && run.duration > run.settle)) {
    return Fail(why, "--duration must exceed the settle time, " + FormatNumber(run.settle) + " s (got " +
                         FormatNumber(run.duration) + ")");
  }
  if (run.duration > kMaxEvaluationDuration) {
    return Fail(why, "--duration must be at most " + FormatNumber(kMaxEvaluationDuration) + " s (got " +
                         FormatNumber(run.duration) + ")");
  }
  if (!(std::isfinite(run.settle) && run.settle >= 0)) return Fail(why, "settle must be >= 0 s");
  if (run.threads < 0 || run.threads > 1024) return Fail(why, "--threads must be in [0, 1024]");
  return true;
}

Json ToJson(const EvaluationCheck& c) {
  Json j{{"speed", c.speed},
         {"extrapolated", c.extrapolated},
         {"generalised_fell", c.generalised_fell},
         {"generalised_cost", c.generalised_cost},
         {"rcf_cost", c.rcf_cost},
         {"generalised_below_rcf", c.generalised_cost < c.rcf_cost}};
  if (c.has_direct) {
    j["direct_cost"] = c.direct_cost;
    j["generalised_over_direct"] = c.generalised_cost / c.direct_cost - 1;
    j["within_15_percent_of_direct"] = c.generalised_cost <= 1.15 * c.direct_cost;
  }
  return j;
}

Json EvaluateJobSummary::ToJson(const EvaluateJobOptions& options) const {
  Json rows = Json::array(), checks_json = Json::array();
  for (const EvaluationResult& r : results) rows.push_back(gaitlab::ToJson(r));
  for (const EvaluationCheck& c : checks) checks_json.push_back(gaitlab::ToJson(c));
  return Json{{"model", options.model_path}, {"duration", options.run.duration}, {"results", rows},
              {"checks", checks_json}};
}

EvaluateJobSummary RunEvaluateJob(std::shared_ptr<const RobotModel> model, const PlantParams& plant,
                                  const TrotParams& trot, const EvaluateJobOptions& options) {
  RequireValid(options);
  const SpeedModel sm = SpeedModel::Load(options.model_path);
  const Legs legs(*model);
  std::vector<std::vector<EvaluationCandidate>> candidates;
  for (double v : options.speeds) {
    std::vector<EvaluationCandidate> c;
    c.push_back({"rcf", DefaultTrotPolicy(*model, legs, v)});
    c.push_back({"generalised", sm.Predict(v)});
    const size_t near = NearestLearnedSpeed(sm.speeds(), v);
    char label[48];
    std::snprintf(label, sizeof label, "nearest %.2f", sm.speeds()[near]);
    c.push_back({label, sm.MakePolicy(sm.training_values()[near])});
    if (!options.direct.empty()) {
      const std::string path = SpeedDir(options.direct, v) + "/policy.json";
      if (FileExists(path)) c.push_back({"direct", TrotPolicy::Load(path, c[0].policy)});
    }
    candidates.push_back(std::move(c));
  }
  EvaluateJobSummary s;
  s.results = EvaluatePolicies(model, plant, trot, options.speeds, candidates, options.run);
  size_t k = 0;
  for (size_t i = 0; i < options.speeds.size(); ++i) {
    const EvaluationResult& rcf = s.results[k];
    const EvaluationResult& gen = s.results[k + 1];
    EvaluationCheck check;
    check.speed = options.speeds[i];
    check.extrapolated = sm.Extrapolates(check.speed);
    check.generalised_fell = gen.summary.fell;
    check.generalised_cost = gen.cost.total;
    check.rcf_cost = rcf.cost.total;
    for (size_t j = 0; j < candidates[i].size(); ++j, ++k) {
      if (s.results[k].label != "direct") continue;
      check.has_direct = true;
      check.direct_cost = s.results[k].cost.total;
    }
    s.checks.push_back(check);
  }
  if (!options.out.empty()) WriteFileAtomic(options.out, s.ToJson(options).dump(2) + "\n");
  return s;
}

}  // namespace gaitlab
