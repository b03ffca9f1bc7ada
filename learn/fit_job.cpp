// The fit job: speed model, gait table, plots and the clamps on the grid.
#include "learn/fit_job.h"

#include "learn/gait_table.h"
#include "lib/io.h"

namespace gaitlab {

bool FitJobOptions::IsValid(std::string* why) const {
  if (policies.empty()) return Fail(why, "policies must name a folder of learned policies");
  if (model_out.empty()) return Fail(why, "model_out must name the model file to write");
  std::string sub;
  if (!fit.IsValid(&sub)) return Fail(why, "speed model: " + sub);
  return true;
}

Json FitJobSummary::ToJson(const FitJobOptions& o) const {
  Json j = fit.ToJson();
  j["model"] = o.model_out;
  j["sources"] = sources;
  if (!o.table_json.empty()) j["table_json"] = o.table_json;
  if (!o.table_csv.empty()) j["table_csv"] = o.table_csv;
  if (!o.plots.empty()) j["plots"] = Json{{"dir", o.plots}, {"status", plots}};
  j["clamped"] = clamped;
  j["screened"] = gaitlab::ToJson(screened);
  return j;
}

FitJobSummary RunFitJob(const FitJobOptions& o) {
  RequireValid(o, "invalid fit options");
  std::vector<LearnedPolicy> policies = LoadLearnedPolicies(o.policies);
  FitJobSummary s;
  if (o.fit.screen) s.screened = ScreenAndCheck(&policies, o.policies);
  const SpeedModel model = SpeedModel::Fit(policies, o.fit);
  model.Save(o.model_out);
  if (!o.runtime_json.empty()) WriteFileAtomic(o.runtime_json, model.RuntimeJson().dump(1) + "\n");
  WriteGaitTable(model, o.table_json, o.table_csv);
  if (!o.plots.empty()) s.plots = PlotGaitTable(GaitTableJson(model), o.plots);
  s.fit = model.Summary();
  s.sources = model.sources();
  for (double v : GaitTableSpeeds(o.fit)) {
    for (const std::string& name : model.PredictDetail(v).clamped) {
      s.clamped[name].push_back(v);
      auto it = s.clamped_only_extrapolated.emplace(name, true).first;
      it->second = it->second && model.Extrapolates(v);
    }
  }
  return s;
}

}  // namespace gaitlab
