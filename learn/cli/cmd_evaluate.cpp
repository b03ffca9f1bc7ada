// gaitlab evaluate: the generalised (speed-model) policy at speeds that were not learned, next to
// the RCF default, the nearest learned policy and (if given) policies learned at those speeds.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/evaluation.h"
#include "learn/speed_model.h"
#include "lib/io.h"

namespace gaitlab::cli {

void RegisterEvaluate(CLI::App& root) {
  struct Args : RobotArgs {
    std::string model_file, speeds = "0.4,0.9,1.3,1.8", direct, out;
    EvaluationOptions eval;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "evaluate", "simulate the generalised policy at given speeds next to the RCF default and learned policies");
  args->AddTo(cmd, false);
  cmd->add_option("--model", args->model_file, "speed model (model.json from gaitlab table or fit)")->required();
  cmd->add_option("--speeds", args->speeds, "speeds (m/s): comma list or FIRST:LAST:STEP")->capture_default_str();
  cmd->add_option("--direct", args->direct, "folder with policies learned at these speeds: DIR/speed_V/policy.json");
  cmd->add_option("--duration", args->eval.duration, "simulated seconds per run")->capture_default_str();
  cmd->add_option("--threads", args->eval.threads, "threads (0 = one per core)")->capture_default_str();
  cmd->add_option("--out", args->out, "also write the JSON result to this file");
  cmd->footer("Each speed's cost weights are normalised on the RCF default's run there (it scores 6 when it "
              "does not fall); lower is better.  Parameter groups for --config/--set: trot, contact, ground, "
              "limits, sim.");
  cmd->callback([args] {
    const std::vector<double> speeds = ParseSpeedList(args->speeds, "--speeds");
    auto model = args->LoadModel();
    const Legs legs(*model);
    TrotParams trot;
    ConfigSet set;
    set.Bind("trot", &trot);
    const PlantParams params = args->LoadParams(&set);
    const SpeedModel sm = SpeedModel::Load(args->model_file);
    std::vector<std::vector<EvaluationCandidate>> cands;
    for (double v : speeds) {
      std::vector<EvaluationCandidate> c;
      c.push_back({"rcf", DefaultTrotPolicy(*model, legs, v)});
      c.push_back({"generalised", sm.Predict(v)});
      size_t near = 0;
      for (size_t i = 1; i < sm.speeds().size(); ++i)
        if (std::abs(sm.speeds()[i] - v) < std::abs(sm.speeds()[near] - v)) near = i;
      char label[48];
      std::snprintf(label, sizeof label, "nearest %.2f", sm.speeds()[near]);
      c.push_back({label, sm.MakePolicy(sm.training_values()[near])});
      if (!args->direct.empty()) {
        const std::string path = SpeedDir(args->direct, v) + "/policy.json";
        if (FileExists(path)) c.push_back({"direct", TrotPolicy::Load(path, c[0].policy)});
      }
      cands.push_back(std::move(c));
    }
    const std::vector<EvaluationResult> res = EvaluatePolicies(model, params, trot, speeds, cands, args->eval);

    Json rows = Json::array(), checks = Json::array();
    size_t k = 0;
    for (size_t i = 0; i < speeds.size(); ++i) {
      const EvaluationResult& rcf = res[k];
      const EvaluationResult& gen = res[k + 1];
      Json check{{"speed", speeds[i]},
                 {"extrapolated", sm.Extrapolates(speeds[i])},
                 {"generalised_fell", gen.summary.fell},
                 {"generalised_cost", gen.cost.total},
                 {"rcf_cost", rcf.cost.total},
                 {"generalised_below_rcf", gen.cost.total < rcf.cost.total}};
      for (size_t j = 0; j < cands[i].size(); ++j, ++k) {
        rows.push_back(ToJson(res[k]));
        if (res[k].label == "direct") {
          check["direct_cost"] = res[k].cost.total;
          check["generalised_over_direct"] = gen.cost.total / res[k].cost.total - 1;
          check["within_15_percent_of_direct"] = gen.cost.total <= 1.15 * res[k].cost.total;
        }
      }
      checks.push_back(check);
    }
    const Json out{{"model", args->model_file}, {"duration", args->eval.duration}, {"results", rows}, {"checks", checks}};
    if (!args->out.empty()) WriteFileAtomic(args->out, out.dump(2) + "\n");
    if (args->json) return PrintJson(out);
    std::printf("%-6s %-13s %-5s %7s %7s %6s %7s | %6s %6s %6s %6s %6s %6s %6s\n", "speed", "policy", "fell",
                "v m/s", "err %", "CoT", "total", "speed", "energy", "joint", "torque", "p-r", "fall", "ctrl");
    for (const EvaluationResult& r : res) {
      const TrotCost& c = r.cost;
      std::printf("%-6.2f %-13s %-5s %7.3f %7.1f %6.3f %7.3f | %6.3f %6.3f %6.3f %6.3f %6.3f %6.2f %6.3f\n", r.speed,
                  r.label.c_str(), r.summary.fell ? "yes" : "no", r.summary.mean_speed, 100 * r.summary.speed_error,
                  r.summary.cot, c.total, c.speed, c.energy, c.joint_limits, c.torques, c.pitch_roll, c.fall,
                  c.control);
    }
    for (const Json& c : checks) {
      std::printf("%.2f m/s: generalised %s, cost %.3f vs RCF %.3f (%s)", c["speed"].get<double>(),
                  c["generalised_fell"].get<bool>() ? "FELL" : "no fall", c["generalised_cost"].get<double>(),
                  c["rcf_cost"].get<double>(), c["generalised_below_rcf"].get<bool>() ? "lower" : "NOT lower");
      if (c.contains("direct_cost"))
        std::printf(", direct %.3f (generalised %+.1f%%)", c["direct_cost"].get<double>(),
                    100 * c["generalised_over_direct"].get<double>());
      std::printf("%s\n", c["extrapolated"].get<bool>() ? " [extrapolated]" : "");
    }
  });
}

}  // namespace gaitlab::cli
