// gaitlab runtime: writes the gait-table runtime's file (runtime.json) from a speed model, and
// queries it the way a robot's controller does (learn/runtime/gait_runtime.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "learn/runtime/gait_runtime.h"
#include "learn/speed_model.h"
#include "lib/io.h"

namespace gaitlab::cli {

void RegisterRuntime(CLI::App& root) {
  struct Args {
    std::string model, out, runtime;
    std::vector<double> speeds;
    double phase = 0;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "runtime", "write a speed model's runtime.json (for the gait-table runtime) and/or query one at speeds");
  cmd->add_option("--model", args->model, "speed model JSON (model.json from fit or table) to export");
  cmd->add_option("--out", args->out, "runtime.json to write (with --model)");
  cmd->add_option("--runtime", args->runtime, "runtime.json to query (default: the one --out wrote)");
  cmd->add_option("--speeds", args->speeds, "speeds (m/s) to query")->delimiter(',');
  cmd->add_option("--phase", args->phase, "gait phase (rad) of the printed gains")->capture_default_str();
  cmd->add_flag("--json", args->json, "print the queries as JSON");
  cmd->callback([args] {
    Require(!args->model.empty() || !args->runtime.empty(), "runtime: give --model (and --out) or --runtime");
    Require(args->model.empty() || !args->out.empty(), "runtime: --model needs --out (the runtime.json to write)");
    Require(std::isfinite(args->phase), "--phase must be a finite number");
    std::string path = args->runtime;
    if (!args->model.empty()) {
      const SpeedModel model = SpeedModel::Load(args->model);
      WriteFileAtomic(args->out, model.RuntimeJson().dump(1) + "\n");
      if (path.empty()) path = args->out;
      if (!args->json) std::printf("wrote %s from %s\n", args->out.c_str(), args->model.c_str());
    }
    if (args->speeds.empty()) return;
    runtime::GaitRuntime table;
    try {
      table = runtime::GaitRuntime::Load(path);
    } catch (const std::exception& e) {
      throw Error(e.what());
    }
    runtime::GaitQuery q = table.NewQuery();
    Json out = Json::array();
    const char* joints[] = {"HAA", "HFE", "KFE"};
    for (double v : args->speeds) {
      Require(std::isfinite(v), "--speeds: not a finite number");
      table.Predict(v, &q);
      Json j{{"speed", v}, {"extrapolated", q.extrapolated}};
      const char* wcpg[] = {"H", "L", "d", "f", "V"};
      for (int p = 0; p < 5; ++p) j[wcpg[p]] = {{"mean", q.mean[p]}, {"sd", q.sd[p]}};
      for (int k = 0; k < 2; ++k)
        for (int g = 0; g < 3; ++g) {
          double sd;
          const double m = table.Gain(q, static_cast<runtime::GainKind>(k), static_cast<runtime::JointGroupIndex>(g),
                                      args->phase, &sd);
          j[std::string(k == 0 ? "kp_" : "kd_") + joints[g]] = {{"mean", m}, {"sd", sd}};
        }
      out.push_back(j);
      if (!args->json) {
        std::printf("%.3f m/s%s: H %.4f L %.4f d %.3f f %.3f V %.3f | at phase %.2f: KP %.1f/%.1f/%.1f (sd %.1f/%.1f/%.1f)\n",
                    v, q.extrapolated ? " (extrapolated)" : "", q.mean[0], q.mean[1], q.mean[2], q.mean[3], q.mean[4],
                    args->phase, j["kp_HAA"]["mean"].get<double>(), j["kp_HFE"]["mean"].get<double>(),
                    j["kp_KFE"]["mean"].get<double>(), j["kp_HAA"]["sd"].get<double>(),
                    j["kp_HFE"]["sd"].get<double>(), j["kp_KFE"]["sd"].get<double>());
      }
    }
    if (args->json) PrintJson(out);
  });
}

}  // namespace gaitlab::cli
