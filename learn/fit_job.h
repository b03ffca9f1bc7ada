// The fit job (gaitlab fit): the speed model over a folder of learned policies, its gait table and
// plots, and where on the grid its means had to be clamped.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "learn/speed_model.h"
#include "lib/config.h"

namespace gaitlab {

/// What the fit job reads and writes ("" for an optional output: not written).
struct FitJobOptions {
  std::string policies;    ///< folder of learned policies (LoadLearnedPolicies)
  std::string model_out;   ///< model.json to write
  std::string table_json;  ///< gait table JSON (optional)
  std::string table_csv;   ///< gait table CSV (optional)
  std::string runtime_json;  ///< the gait-table runtime's file (optional; SpeedModel::RuntimeJson)
  std::string plots;       ///< folder for the gait table's plot data and PNGs (optional)
  SpeedModelOptions fit;   ///< the model, its clamps and grid

  /// False, naming the field, unless policies and model_out are given and `fit` is valid.
  bool IsValid(std::string* why) const;
};

struct FitJobSummary {
  SpeedModelSummary fit;             ///< per group and per parameter
  std::vector<std::string> sources;  ///< the policy files fitted, by learned speed
  std::vector<PolicyScreen> screened;  ///< every policy read, with its verdict (empty with fit.screen off)
  std::string plots;                 ///< PlotGaitTable's status ("" when no plots were asked for)
  /// Parameter -> the grid speeds (m/s, ascending) where its mean was clamped to a valid value.
  std::map<std::string, std::vector<double>> clamped;
  /// Parameter -> true if every one of its clamped speeds lies outside the learned range.
  std::map<std::string, bool> clamped_only_extrapolated;
  /// The fit summary's JSON with "model", "sources", "clamped" and the outputs written.
  Json ToJson(const FitJobOptions& options) const;
};

/// Runs the fit job.  Throws Error naming the option, folder or file on bad input.
FitJobSummary RunFitJob(const FitJobOptions& options);

}  // namespace gaitlab
