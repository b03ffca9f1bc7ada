// gaitlab info: what the URDF loader made of a robot.
#include <cstdio>
#include <memory>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "plant/plant.h"
#include "lib/json.h"

namespace gaitlab::cli {

void RegisterInfo(CLI::App& root) {
  auto args = std::make_shared<RobotArgs>();
  CLI::App* cmd = root.add_subcommand("info", "robot summary: mass, mobilities, joints, feet");
  args->AddTo(cmd);
  cmd->callback([args] {
    auto model = args->LoadModel();
    Plant plant(model, args->LoadParams());
    Json j;
    j["robot"] = model->name;
    j["source"] = model->source;
    j["mass"] = model->TotalMass();
    j["dofs"] = plant.NumMobilities();
    j["bodies"] = model->bodies.size();
    Json joints = Json::array();
    for (int jx = 0; jx < plant.NumJoints(); ++jx) {
      const BodySpec& b = plant.JointSpec(jx);
      joints.push_back({{"name", b.joint}, {"type", JointTypeName(b.type)}, {"lower", JsonFiniteOrNull(b.lower)},
                        {"upper", JsonFiniteOrNull(b.upper)}, {"effort", JsonFiniteOrNull(b.effort)}, {"velocity", JsonFiniteOrNull(b.velocity)}});
    }
    j["joints"] = joints;
    Json feet = Json::array();
    for (const FootSpec& f : model->feet) feet.push_back({{"link", f.link}, {"radius", f.radius}});
    j["feet"] = feet;
    if (args->json) return PrintJson(j);
    std::printf("robot %s (%s)\n  mass %.6g kg, %d mobilities, %zu moving bodies\n", model->name.c_str(),
                model->source.c_str(), model->TotalMass(), plant.NumMobilities(), model->bodies.size());
    std::printf("  %-28s %-10s %10s %10s %8s %8s\n", "joint", "type", "lower", "upper", "effort", "vel");
    for (const auto& jt : joints)
      std::printf("  %-28s %-10s %10s %10s %8s %8s\n", jt["name"].get<std::string>().c_str(),
                  jt["type"].get<std::string>().c_str(), jt["lower"].dump().c_str(), jt["upper"].dump().c_str(),
                  jt["effort"].dump().c_str(), jt["velocity"].dump().c_str());
    for (const FootSpec& f : model->feet) std::printf("  foot %s  radius %.5g m\n", f.link.c_str(), f.radius);
  });
}

}  // namespace gaitlab::cli
