// gaitlab fit: the speed model over policies learned at several speeds, its gait table and plots.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/fit_job.h"
#include "learn/speed_model.h"

namespace gaitlab::cli {
void RegisterFit(CLI::App& root) {
  struct Args {
    std::string policies, out, table_json, table_csv, runtime_json, plots, config;
    std::vector<std::string> sets;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "fit", "fit the speed model (one GP per parameter group) to learned policies; write model and gait table");
  cmd->add_option("--policies", args->policies, "folder of learned policies: DIR/*/policy.json, DIR/*.json with 'speed'")
      ->required();
  cmd->add_option("--out", args->out, "model JSON to write")->required();
  cmd->add_option("--table-json", args->table_json, "gait table JSON to write (for simulate --table)");
  cmd->add_option("--table-csv", args->table_csv, "gait table CSV to write");
  cmd->add_option("--runtime-json", args->runtime_json,
                  "the gait-table runtime's file to write (runtime.json, read by learn/runtime/gait_runtime.h)");
  cmd->add_option("--plots", args->plots, "folder for gnuplot data and PNGs (KFE stiffness surface, WCPG vs speed)");
  cmd->add_option("--config", args->config, "options file (JSON/YAML) with groups speed_model, gp_wcpg, gp_kp, gp_kd, gp_trunk");
  cmd->add_option("--set", args->sets, "group.field=value, e.g. speed_model.grid_max=2.5 or gp_kp.restarts=8");
  cmd->add_flag("--json", args->json, "print the fit summary as JSON");
  cmd->callback([args] {
    SpeedModelOptions options;
    ConfigSet set;
    set.Bind("speed_model", &options);
    for (int g = 0; g < kNumSpeedGroups; ++g) set.Bind(std::string("gp_") + SpeedGroupName(g), &options.gp(g));
    if (!args->config.empty()) set.LoadFile(args->config);
    set.ApplySets(args->sets);
    RequireValid(options, "invalid speed-model options");

    FitJobOptions job;
    job.policies = args->policies;
    job.model_out = args->out;
    job.table_json = args->table_json;
    job.table_csv = args->table_csv;
    job.runtime_json = args->runtime_json;
    job.plots = args->plots;
    job.fit = options;
    const FitJobSummary summary = RunFitJob(job);
    if (args->json) return PrintJson(summary.ToJson(job));
    std::printf("%s", summary.fit.Report().c_str());
    if (!summary.screened.empty()) std::printf("\n%s", ScreenReport(summary.screened).c_str());
    std::printf("\nclamped to valid values on the grid: %s\n", summary.clamped.empty() ? "none" : "");
    for (const auto& [name, speeds] : summary.clamped) {
      std::printf("  %-14s at %zu speeds, %.3g to %.3g m/s%s\n", name.c_str(), speeds.size(), speeds.front(),
                  speeds.back(),
                  summary.clamped_only_extrapolated.at(name) ? " (all extrapolated)" : " (some inside the learned range)");
    }
    std::printf("\nmodel: %s\n", args->out.c_str());
    if (!args->table_json.empty()) std::printf("gait table: %s\n", args->table_json.c_str());
    if (!args->table_csv.empty()) std::printf("gait table CSV: %s\n", args->table_csv.c_str());
    if (!args->runtime_json.empty()) std::printf("runtime: %s\n", args->runtime_json.c_str());
    if (!args->plots.empty()) std::printf("plots: %s (%s)\n", args->plots.c_str(), summary.plots.c_str());
  });
}

}  // namespace gaitlab::cli
