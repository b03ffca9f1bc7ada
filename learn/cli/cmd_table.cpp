// gaitlab table: learns a policy at each speed of a range, fits the speed model, writes the gait
// table and its plots (Pontón et al. 2014 §IV, Fig. 6).  The main job of the tool.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/gait_table.h"
#include "learn/speed_model.h"
#include "learn/trot_learner.h"
#include "lib/io.h"
#include "lib/plot.h"

namespace gaitlab::cli {

void RegisterTable(CLI::App& root) {
  struct Args : RobotArgs {
    std::string speeds = "0.25:2.0:0.25", out = "gait_table_out";
    bool resume = false, quiet = false;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "table", "learn a policy per speed, fit the speed model (GP) and write the gait table with plots");
  args->AddTo(cmd, false);
  cmd->add_option("--speeds", args->speeds, "speeds to learn: FIRST:LAST:STEP or a comma list (m/s)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "output directory")->capture_default_str();
  cmd->add_option("--threads", args->threads, "rollout threads (0 = one per core)")->capture_default_str()->check(CLI::Range(0, 1024));
  cmd->add_flag("--resume", args->resume, "continue a table run in --out (finished speeds are kept)");
  cmd->add_flag("--quiet", args->quiet, "no progress bars");
  cmd->footer("Parameter groups for --config/--set: learn (per-speed learning; learn.speed is ignored), "
              "speed_model, gp_wcpg, gp_kp, gp_kd, gp_trunk, trot, contact, ground, limits, sim.  Writes "
              "OUT/policies/speed_V/ (one gaitlab learn output per speed), OUT/model.json, "
              "OUT/gait_table.json, OUT/gait_table.csv, OUT/plots/*.png and OUT/table.json.");
  cmd->callback([args] {
    const std::vector<double> speeds = ParseSpeedList(args->speeds, "--speeds");
    Require(speeds.size() >= 2, "--speeds: the speed model needs at least 2 speeds");
    auto model = args->LoadModel();
    const Legs legs(*model);
    TrotParams trot;
    LearnOptions learn;
    SpeedModelOptions fit;
    ConfigSet set;
    set.Bind("learn", &learn);
    set.Bind("trot", &trot);
    set.Bind("speed_model", &fit);
    for (int g = 0; g < kNumSpeedGroups; ++g) set.Bind(std::string("gp_") + SpeedGroupName(g), &fit.gp(g));
    const PlantParams params = args->LoadParams(&set);
    RequireValid(fit, "invalid speed-model options");
    const std::string pol_dir = args->out + "/policies";
    MakeDirectories(pol_dir);

    // 1. One learning run per speed (skipped when finished, resumed when checkpointed).
    const auto t0 = std::chrono::steady_clock::now();
    Json table_log = Json::array();
    int learned_now = 0;
    double learned_time = 0;
    for (size_t i = 0; i < speeds.size(); ++i) {
      const double v = speeds[i];
      const std::string dir = SpeedDir(pol_dir, v);
      const bool finished = FileExists(dir + "/learn.json") && FileExists(dir + "/policy.json");
      const bool started = FileExists(dir + "/checkpoint.json");
      if (finished || started)
        Require(args->resume, dir + " holds earlier work: pass --resume to continue the table, or choose another --out");
      const int remaining = static_cast<int>(speeds.size() - i);
      if (finished) {
        std::fprintf(stderr, "[%zu/%zu] %.2f m/s: done earlier, kept\n", i + 1, speeds.size(), v);
      } else {
        std::string eta = "";
        if (learned_now > 0) {
          char buf[64];
          std::snprintf(buf, sizeof buf, ", table ETA %.0f min", learned_time / learned_now * remaining / 60);
          eta = buf;
        }
        std::fprintf(stderr, "[%zu/%zu] %.2f m/s: learning%s\n", i + 1, speeds.size(), v, eta.c_str());
        LearnOptions lo = learn;
        lo.speed = v;
        const auto s0 = std::chrono::steady_clock::now();
        const TrotLearner learner(model, params, trot, DefaultTrotPolicy(*model, legs, v), lo);
        const LearnResult r = learner.Run(dir, started, args->threads, !args->quiet);
        WriteLearnOutputs(dir, r, learner.space(), lo, model->name);
        learned_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
        ++learned_now;
      }
      const Json lj = Json::parse(ReadFile(dir + "/learn.json"));
      Json entry{{"speed", v},
                 {"dir", dir},
                 {"wall_time", lj.at("wall_time")},
                 {"cost_reduction", lj.at("cost_reduction")},
                 {"initial_cost", lj.at("initial_cost").at("total")},
                 {"final_cost", lj.at("final_cost").at("total")}};
      if (lj.contains("validation")) entry["validation"] = lj.at("validation");
      table_log.push_back(entry);
      std::fprintf(stderr, "[%zu/%zu] %.2f m/s: cost %.3f -> %.3f (%.0f s)\n", i + 1, speeds.size(), v,
                   entry["initial_cost"].get<double>(), entry["final_cost"].get<double>(),
                   entry["wall_time"].get<double>());
    }

    // 2. The speed model and the table.
    std::fprintf(stderr, "fitting the speed model over %zu speeds\n", speeds.size());
    const SpeedModel sm = SpeedModel::Fit(LoadLearnedPolicies(pol_dir), fit);
    sm.Save(args->out + "/model.json");
    WriteGaitTable(sm, args->out + "/gait_table.json", args->out + "/gait_table.csv");
    const std::string plots = RunGnuplot(WriteGaitTablePlotFiles(GaitTableJson(sm), args->out + "/plots"));
    double learn_total = 0;
    for (const Json& e : table_log) learn_total += e.at("wall_time").get<double>();
    const double session = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Json summary{{"robot", model->name},
                       {"speeds", table_log},
                       {"learning_wall_time", learn_total},
                       {"session_wall_time", session},
                       {"fit", sm.Summary().ToJson()},
                       {"plots", plots}};
    WriteFileAtomic(args->out + "/table.json", summary.dump(2) + "\n");
    if (args->json) return PrintJson(summary);
    std::printf("%s", sm.Summary().Report().c_str());
    std::printf("\ngait table over %zu learned speeds: learning %.1f min in all (this session %.1f min)\n",
                speeds.size(), learn_total / 60, session / 60);
    std::printf("wrote %s/{model.json,gait_table.json,gait_table.csv,table.json}, plots: %s\n", args->out.c_str(),
                plots.c_str());
  });
}

}  // namespace gaitlab::cli
