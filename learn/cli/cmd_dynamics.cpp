// gaitlab dynamics: joint torques from inverse dynamics at a given joint state.
#include <cstdio>
#include <memory>
#include <sstream>

#include "learn/cli/commands.h"
#include "learn/cli/common.h"
#include "plant/plant.h"

namespace gaitlab::cli {

void RegisterDynamics(CLI::App& root) {
  struct Args : RobotArgs {
    std::vector<std::string> joints;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "dynamics", "inverse dynamics: tau for --joint NAME=q,qd,qdd (unnamed joints at rest at 0; base at rest)");
  args->AddTo(cmd);
  cmd->add_option("--joint", args->joints, "NAME=q,qd,qdd (rad, rad/s, rad/s^2); repeatable");
  cmd->callback([args] {
    auto model = args->LoadModel();
    Plant plant(model, args->LoadParams());
    SimTK::Vector q(plant.NumJoints(), 0.0), qd(plant.NumJoints(), 0.0);
    SimTK::Vector udot(plant.NumMobilities(), 0.0);
    for (const std::string& spec : args->joints) {
      const auto eq = spec.find('=');
      Require(eq != std::string::npos, "--joint expects NAME=q,qd,qdd, got '" + spec + "'");
      const int j = plant.JointIndex(spec.substr(0, eq));
      std::vector<double> v = config_detail::ParseDoubleList(spec.substr(eq + 1), "--joint " + spec.substr(0, eq));
      Require(v.size() == 3, "--joint " + spec.substr(0, eq) + " needs three numbers q,qd,qdd");
      q[j] = v[0];
      qd[j] = v[1];
      udot[plant.JointU(j)] = v[2];
    }
    plant.SetJointPositions(q);
    plant.SetJointVelocities(qd);
    const SimTK::Vector tau = plant.InverseDynamics(udot);
    Json j, t = Json::object();
    for (int k = 0; k < plant.NumJoints(); ++k) t[plant.JointName(k)] = tau[plant.JointU(k)];
    j["tau"] = t;
    if (!args->fixed_base) {
      std::vector<double> base;
      for (int k = 0; k < 6 && k < plant.NumMobilities(); ++k) base.push_back(tau[k]);
      j["base_wrench"] = base;  // residual on the floating base (Nm, N), no ground contact
    }
    if (args->json) return PrintJson(j);
    for (auto it = t.begin(); it != t.end(); ++it) std::printf("%-28s %12.6f Nm\n", it.key().c_str(), it->get<double>());
  });
}

}  // namespace gaitlab::cli
