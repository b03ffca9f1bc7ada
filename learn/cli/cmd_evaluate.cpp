// gaitlab evaluate: the generalised (speed-model) policy at speeds that were not learned, next to
// the RCF default, the nearest learned policy and (if given) policies learned at those speeds.
#include <cstdio>
#include <memory>
#include <string>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "gait/robot_defaults.h"
#include "learn/evaluation.h"
#include "learn/speed_list.h"

namespace gaitlab::cli {

void RegisterEvaluate(CLI::App& root) {
  struct Args : RobotArgs {
    std::string speeds;
    EvaluateJobOptions job;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "evaluate", "simulate the generalised policy at given speeds next to the RCF default and learned policies");
  args->AddTo(cmd, false);
  cmd->add_option("--model", args->job.model_path, "speed model (model.json from gaitlab table or fit)")->required();
  cmd->add_option("--speeds", args->speeds, "speeds (m/s): comma list or FIRST:LAST:STEP; default: between the default table's grid "
                  "points, at 1.6, 3.6, 5.2 and 7.2 steps (HyQ: 0.4,0.9,1.3,1.8)");
  cmd->add_option("--direct", args->job.direct, "folder with policies learned at these speeds: DIR/speed_V/policy.json");
  cmd->add_option("--duration", args->job.run.duration, "simulated seconds per run")->capture_default_str();
  cmd->add_option("--threads", args->job.run.threads, "threads (0 = one per core)")->capture_default_str();
  cmd->add_option("--out", args->job.out, "also write the JSON result to this file");
  cmd->footer("Each speed's cost weights are normalised on the RCF default's run there (it scores 6 when it "
              "does not fall and no term is below its floor); lower is better.  Parameter groups for --config/--set: trot, contact, ground, "
              "limits, sim.");
  cmd->callback([args] {
    EvaluateJobOptions job = args->job;
    auto model = args->LoadModel();
    const RobotDefaults defaults = DeriveDefaults(*model, Legs(*model));
    job.speeds = args->speeds.empty() ? defaults.EvaluationSpeeds() : ParseSpeedList(args->speeds, "--speeds");
    RequireValid(job);
    TrotParams trot = defaults.trot;
    ConfigSet set;
    set.Bind("trot", &trot);
    const PlantParams params = args->LoadParams(&set, defaults.plant);
    const EvaluateJobSummary summary = RunEvaluateJob(model, params, trot, job);
    if (args->json) return PrintJson(summary.ToJson(job));
    std::printf("%-6s %-13s %-5s %7s %7s %6s %7s | %6s %6s %6s %6s %6s %6s %6s\n", "speed", "policy", "fell",
                "v m/s", "err %", "CoT", "total", "speed", "energy", "joint", "torque", "p-r", "fall", "ctrl");
    for (const EvaluationResult& r : summary.results) {
      const TrotCost& c = r.cost;
      std::printf("%-6.2f %-13s %-5s %7.3f %7.1f %6.3f %7.3f | %6.3f %6.3f %6.3f %6.3f %6.3f %6.2f %6.3f\n", r.speed,
                  r.label.c_str(), r.summary.fell ? "yes" : "no", r.summary.mean_speed, 100 * r.summary.speed_error,
                  r.summary.cot, c.total, c.speed, c.energy, c.joint_limits, c.torques, c.pitch_roll, c.fall,
                  c.control);
    }
    for (const EvaluationCheck& c : summary.checks) {
      std::printf("%.2f m/s: generalised %s, cost %.3f vs RCF %.3f (%s)", c.speed,
                  c.generalised_fell ? "FELL" : "no fall", c.generalised_cost, c.rcf_cost,
                  c.generalised_cost < c.rcf_cost ? "lower" : "NOT lower");
      if (c.has_direct)
        std::printf(", direct %.3f (generalised %+.1f%%)", c.direct_cost,
                    100 * (c.generalised_cost / c.direct_cost - 1));
      std::printf("%s\n", c.extrapolated ? " [extrapolated]" : "");
    }
  });
}

}  // namespace gaitlab::cli
