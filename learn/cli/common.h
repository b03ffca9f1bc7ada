// CLI plumbing shared by the gaitlab subcommands: robot selection, parameter files and
// --set overrides, JSON/console output.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gait/leg_kinematics.h"
#include "gait/robot_defaults.h"
#include "gait/trot_policy.h"
#include "lib/config.h"
#include "plant/params.h"
#include "plant/robot_model.h"
#include "plant/robot_profile.h"

namespace gaitlab::cli {

/// A robot as the command line selected it: the loaded model and where it came from.
struct LoadedRobot {
  std::shared_ptr<const RobotModel> model;
  std::string urdf;                     ///< the URDF file read
  ModelOptions options;                 ///< what the loader was given (feet from the profile)
  RobotProfile profile;                 ///< profile.source == "": none was used
  std::vector<ProfileChange> changes;   ///< limits and home positions the profile replaced
};

/// Options every simulation subcommand takes.
struct RobotArgs {
  std::string robot;                    ///< --robot NAME: $DataDir/robots/NAME/ (URDF + profile)
  std::string urdf;                     ///< --urdf FILE; empty (and no --robot) = built-in HyQ
  std::string profile;                  ///< --profile FILE; empty = the robot folder's profile.yaml
  bool fixed_base = false;
  std::vector<std::string> foot_links;
  std::string config;                   ///< --config FILE (JSON or YAML)
  std::vector<std::string> sets;        ///< --set group.field=value
  bool json = false;

  void AddTo(CLI::App* cmd, bool with_fixed_base = true);
  /// Loads the selected URDF with the options given and applies its profile.
  std::shared_ptr<const RobotModel> LoadModel() const { return Load().model; }
  /// The same, with the URDF path, loader options, profile and what the profile changed.
  LoadedRobot Load() const;
  /// The URDF file --robot/--urdf select (throws naming the robot or option when unusable).
  std::string UrdfPath() const;
  /// The profile --robot/--profile select; source "" = none.
  RobotProfile Profile() const;
  /// `base` (the plant defaults, or a robot's derived ones: gait/robot_defaults.h), then the
  /// profile's overrides, then --config, then --set, validated. Extra groups may be bound; a
  /// profile override of a known group that this subcommand does not bind (e.g. trot.* in
  /// `info`) is skipped.
  PlantParams LoadParams(ConfigSet* extra = nullptr, const PlantParams& base = PlantParams()) const;
  /// LoadParams for a trot run: the robot's derived plant defaults, with trot.* bound to *trot
  /// (set to the derived trot defaults first) and wcpg.*/gains.* to *policy.
  PlantParams LoadTrotParams(const RobotDefaults& defaults, TrotPolicy* policy, TrotParams* trot) const;
  void Bind(ConfigSet* set, PlantParams* p) const;
};

/// The policy a trot run at `speed` uses: the robot's RCF default, or the policy file (its fields
/// over the default), or the gait table's policy at `speed`; throws Error if both files are given.
TrotPolicy LoadTrotPolicy(const RobotModel& model, const Legs& legs, double speed, const std::string& params_file,
                          const std::string& table_file);

std::string DefaultUrdf();
std::string DataDir();
/// Names of the robot folders under $DataDir/robots (those holding a .urdf), sorted.
std::vector<std::string> KnownRobots();

/// Prints JSON (pretty) on stdout.
void PrintJson(const Json& j);

}  // namespace gaitlab::cli
