// gaitlab contact rest|drop|slope: passive contact scenarios.
#include <cmath>
#include <cstdio>
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "plant/scenarios.h"

namespace gaitlab::cli {

void RegisterContact(CLI::App& root) {
  struct Args : RobotArgs {
    std::string scenario;
    double height = 0.2;
    double angle_deg = 20;
    double duration = 2.0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("contact", "passive contact scenarios: rest, drop, slope");
  cmd->add_option("scenario", args->scenario, "rest | drop | slope")->required()->check(
      CLI::IsMember({"rest", "drop", "slope"}));
  args->AddTo(cmd, false);
  cmd->add_option("--height", args->height, "drop height of the lowest sphere (m)")->capture_default_str()->check(CLI::Range(1e-6, 100.0));
  cmd->add_option("--angle", args->angle_deg, "slope angle (deg)")->capture_default_str()->check(CLI::Range(-60.0, 60.0));
  cmd->add_option("--duration", args->duration, "simulated time (s)")->capture_default_str()->check(CLI::Range(0.001, 1e4));
  cmd->callback([args] {
    auto model = args->LoadModel();
    PlantParams params = args->LoadParams();
    Json j;
    j["scenario"] = args->scenario;
    if (args->scenario == "rest") {
      const RestResult r = RunRest(model, params, args->duration);
      j["weight"] = r.weight;
      j["total_normal_force"] = r.total_normal_force;
      Json feet = Json::array();
      for (const auto& f : r.feet)
        feet.push_back({{"link", f.link}, {"normal_force", f.normal_force}, {"penetration", f.penetration}});
      j["feet"] = feet;
      j["settled"] = r.settled;
      j["base_speed"] = r.base_speed;
      j["height_drift"] = r.height_drift;
      j["status"] = StepStatusName(r.status.status);
      if (!r.status.ok()) j["message"] = r.status.message;
    } else if (args->scenario == "drop") {
      const DropResult r = RunDrop(model, params, args->height, args->duration);
      j["drop_height"] = args->height;
      j["apex_heights"] = r.apex_heights;
      j["restitution"] = r.restitution;
      j["max_energy_increase"] = r.max_energy_increase;
      j["status"] = StepStatusName(r.status.status);
      if (!r.status.ok()) j["message"] = r.status.message;
    } else {
      params.ground.slope = args->angle_deg * M_PI / 180;
      RequireValid(params.ground);
      const SlopeResult r = RunSlope(model, params, args->duration);
      j["angle_deg"] = args->angle_deg;
      j["slide_distance"] = r.slide_distance;
      j["mean_acceleration"] = r.mean_acceleration;
      j["status"] = StepStatusName(r.status.status);
      if (!r.status.ok()) j["message"] = r.status.message;
    }
    if (args->json) return PrintJson(j);
    std::printf("%s\n", j.dump(2).c_str());
  });
}

}  // namespace gaitlab::cli
