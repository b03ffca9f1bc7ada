// gaitlab bench: plant real-time factor, standing and with a trot pattern.
#include <cstdio>
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "plant/bench.h"

namespace gaitlab::cli {

namespace {
Json ToJson(const BenchFigures& b) {
  return {{"sim_time", b.sim_time},           {"wall_time", b.wall_time},
          {"rtf", b.rtf},                     {"steps_per_second", b.steps_per_second},
          {"evals_per_tick", b.evals_per_tick}, {"max_stance_slip", b.max_stance_slip},
          {"mean_stance_slip", b.mean_stance_slip}, {"stance_phases", b.stance_phases},
          {"fell", b.fell},                   {"status", StepStatusName(b.status.status)}};
}
}  // namespace

void RegisterBench(CLI::App& root) {
  struct Args : RobotArgs {
    double duration = 5.0;
    std::vector<std::string> integrators;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("bench", "plant speed: real-time factor standing and trot pattern (2 Hz)");
  args->AddTo(cmd, false);
  cmd->add_option("--duration", args->duration, "simulated seconds per case")->capture_default_str()->check(CLI::Range(0.1, 1e4));
  cmd->add_option("--compare", args->integrators, "also run these integrators (comma list of " + IntegratorNames(",") + ")")
      ->delimiter(',');
  cmd->callback([args] {
    auto model = args->LoadModel();
    const PlantParams base = args->LoadParams();
#ifdef GAITLAB_RELEASE_BUILD
    const char* build = "Release";
#else
    const char* build = "Debug";
#endif
    auto run = [&](const PlantParams& p) {
      const BenchFigures stand = BenchStand(model, p, args->duration);
      const BenchFigures trot = BenchTrotPattern(model, p, args->duration);
      Json j;
      j["integrator"] = p.sim.integrator;
      j["step"] = p.sim.step;
      j["accuracy"] = p.sim.accuracy;
      j["stand_rtf"] = stand.rtf;
      j["trot_pattern_rtf"] = trot.rtf;
      j["stand"] = ToJson(stand);
      j["trot_pattern"] = ToJson(trot);
      if (!args->json)
        std::printf("%-22s stand_rtf %7.2f  trot_pattern_rtf %7.2f  steps/s %8.0f  evals/tick %5.2f  "
                    "slip max %.2f mm mean %.2f mm%s\n",
                    p.sim.integrator.c_str(), stand.rtf, trot.rtf, trot.steps_per_second, trot.evals_per_tick,
                    1e3 * trot.max_stance_slip, 1e3 * trot.mean_stance_slip,
                    trot.status.ok() ? (trot.fell ? "  FELL" : "") : ("  " + trot.status.message).c_str());
      return j;
    };
    Json out = run(base);
    out["robot"] = model->name;
    out["build_type"] = build;
    out["contact"] = gaitlab::ToJson(base.contact);
    Json alts = Json::array();
    for (const std::string& name : args->integrators) {
      PlantParams p = base;
      p.sim.integrator = name;
      RequireValid(p.sim, "--compare");
      alts.push_back(run(p));
    }
    if (!alts.empty()) out["alternatives"] = alts;
    if (args->json) PrintJson(out);
    else std::printf("build %s, robot %s\n", build, model->name.c_str());
  });
}

}  // namespace gaitlab::cli
