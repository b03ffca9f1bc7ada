// gaitlab table: learns a policy at each speed of a range, fits the speed model, writes the gait
// table and its plots (Pontón et al. 2014 §IV, Fig. 6).  The main job of the tool.
#include <cstdio>
#include <memory>
#include <string>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "gait/robot_defaults.h"
#include "learn/speed_list.h"
#include "learn/table_job.h"

namespace gaitlab::cli {

void RegisterTable(CLI::App& root) {
  struct Args : RobotArgs {
    std::string speeds, out = "gait_table_out", groups = LearnOptions().groups, randomize;
    bool resume = false, quiet = false;
    int threads = 0, replicates = 1;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "table", "learn a policy per speed, fit the speed model (GP) and write the gait table with plots");
  args->AddTo(cmd, false);
  cmd->add_option("--speeds", args->speeds, "speeds to learn: FIRST:LAST:STEP or a comma list (m/s); default: 8 round steps up to Froude number 0.7 "
                  "(HyQ: 0.25:2.0:0.25; `gaitlab info` prints a robot's)");
  cmd->add_option("--out", args->out, "output directory")->capture_default_str();
  cmd->add_option("--randomize", args->randomize,
                  "disturb each exploration rollout: name=lo:hi,... over the gaitlab stress scenarios (learn.randomize)");
  cmd->add_option("--groups", args->groups,
                  "parameter groups learned: wcpg, gains or wcpg,gains (learn.groups); the others are held at the "
                  "initial policy")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "rollout threads (0 = one per core)")->capture_default_str()->check(CLI::Range(0, 1024));
  cmd->add_option("--replicates", args->replicates,
                  "learning runs per speed, seeds learn.seed, learn.seed + 1, ...: their scatter is the speed model's "
                  "learning noise")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_flag("--resume", args->resume, "continue a table run in --out (finished speeds are kept)");
  cmd->add_flag("--quiet", args->quiet, "no progress bars");
  cmd->footer("Parameter groups for --config/--set: learn (per-speed learning; learn.speed is ignored), "
              "speed_model, gp_wcpg, gp_kp, gp_kd, gp_trunk, trot, contact, ground, limits, sim.  Writes "
              "OUT/policies/speed_V/ (one gaitlab learn output per speed; speed_V_seedS for --replicates), OUT/model.json, "
              "OUT/gait_table.json, OUT/gait_table.csv, OUT/plots/*.png and OUT/table.json.");
  cmd->callback([args] {
    TableJobOptions job;
    job.out_dir = args->out;
    job.resume = args->resume;
    job.learn.groups = args->groups;
    job.learn.randomize = args->randomize;
    job.threads = args->threads;
    job.replicates = args->replicates;
    job.progress = !args->quiet;
    job.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    auto model = args->LoadModel();
    const RobotDefaults defaults = DeriveDefaults(*model, Legs(*model));
    job.speeds = args->speeds.empty() ? defaults.TableSpeeds() : ParseSpeedList(args->speeds, "--speeds");
    Require(job.speeds.size() >= 2, "--speeds: the speed model needs at least 2 speeds");
    TrotParams trot = defaults.trot;
    ConfigSet set;
    set.Bind("learn", &job.learn);
    set.Bind("trot", &trot);
    set.Bind("speed_model", &job.fit);
    for (int g = 0; g < kNumSpeedGroups; ++g) set.Bind(std::string("gp_") + SpeedGroupName(g), &job.fit.gp(g));
    const PlantParams params = args->LoadParams(&set, defaults.plant);
    RequireValid(job.fit, "invalid speed-model options");

    const TableJobSummary summary = RunTableJob(model, params, trot, job);
    if (args->json) return PrintJson(summary.ToJson());
    std::printf("%s", summary.fit.Report().c_str());
    if (!summary.screened.empty()) std::printf("\n%s", ScreenReport(summary.screened).c_str());
    std::printf("\ngait table over %zu learned speeds: learning %.1f min in all (this session %.1f min)\n",
                summary.speeds.size(), summary.learning_wall_time / 60, summary.session_wall_time / 60);
    std::printf("wrote %s/{model.json,gait_table.json,gait_table.csv,table.json}, plots: %s\n", args->out.c_str(),
                summary.plots.c_str());
  });
}

}  // namespace gaitlab::cli
