#include "learn/cli/common.h"

#include "learn/gait_table.h"
#include "lib/io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace gaitlab::cli {

std::string DataDir() {
  if (const char* d = std::getenv("GAITLAB_DATA")) return d;
  const std::string installed = InstalledShareDir();
  return installed.empty() ? GAITLAB_DATA_DIR : installed;
}

TrotPolicy LoadTrotPolicy(const RobotModel& model, const Legs& legs, double speed, const std::string& params_file,
                          const std::string& table_file) {
  Require(params_file.empty() || table_file.empty(),
          "--params and --table are mutually exclusive (a policy file or a gait table)");
  const TrotPolicy rcf = DefaultTrotPolicy(model, legs, speed);
  if (!params_file.empty()) return TrotPolicy::Load(params_file, rcf);
  if (!table_file.empty()) return PolicyFromTable(table_file, speed);
  return rcf;
}

std::string DefaultUrdf() { return DataDir() + "/robots/hyq/hyq.urdf"; }

namespace fs = std::filesystem;

namespace {
// The .urdf files directly in a folder, sorted.
std::vector<fs::path> UrdfsIn(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".urdf" && it->is_regular_file(ec)) out.push_back(it->path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Every parameter group some subcommand binds: a profile override naming another group is a typo.
const std::vector<std::string> kParameterGroups = {"contact", "ground", "limits", "sim",        "trot",
                                                   "wcpg",    "gains",  "learn",  "speed_model"};
}  // namespace

std::vector<std::string> KnownRobots() {
  std::vector<std::string> names;
  std::error_code ec;
  const fs::path root = fs::path(DataDir()) / "robots";
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec) && !UrdfsIn(it->path()).empty()) names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string RobotArgs::UrdfPath() const {
  Require(robot.empty() || urdf.empty(), "--robot and --urdf are exclusive: a robot folder or a URDF file");
  if (!urdf.empty()) return urdf;
  if (robot.empty()) return DefaultUrdf();
  const std::vector<std::string> known = KnownRobots();
  Require(std::find(known.begin(), known.end(), robot) != known.end(),
          [&] { return "--robot: unknown robot '" + robot + "' (known: " + JoinNames(known) + ")"; });
  const fs::path dir = fs::path(DataDir()) / "robots" / robot;
  const fs::path own = dir / (robot + ".urdf");
  if (fs::is_regular_file(own)) return own.string();
  const std::vector<fs::path> urdfs = UrdfsIn(dir);
  Require(urdfs.size() == 1, [&] {
    return "--robot " + robot + ": " + dir.string() + " holds " + std::to_string(urdfs.size()) + " URDF files and no " +
           robot + ".urdf; name it with --urdf";
  });
  return urdfs[0].string();
}

RobotProfile RobotArgs::Profile() const {
  UrdfPath();  // the --robot/--urdf checks first
  if (!profile.empty()) return LoadProfile(profile);
  if (!robot.empty()) {
    const fs::path p = fs::path(DataDir()) / "robots" / robot / "profile.yaml";
    if (fs::exists(p)) return LoadProfile(p.string());
  }
  return {};
}

LoadedRobot RobotArgs::Load() const {
  LoadedRobot r;
  r.urdf = UrdfPath();
  r.profile = Profile();
  ModelOptions opt;
  opt.fixed_base = fixed_base;
  opt.foot_links = foot_links;
  r.options = ProfileModelOptions(r.profile, opt);
  RobotModel model = LoadUrdf(r.urdf, r.options);
  r.changes = ApplyProfile(r.profile, &model);
  r.model = std::make_shared<const RobotModel>(std::move(model));
  return r;
}

void RobotArgs::AddTo(CLI::App* cmd, bool with_fixed_base) {
  cmd->add_option("--robot", robot,
                  "robot folder data/robots/NAME/ (its URDF and profile.yaml), e.g. hyq, anymal_b, solo12");
  cmd->add_option("--urdf", urdf, "robot URDF file (default: built-in HyQ, data/robots/hyq/hyq.urdf)");
  cmd->add_option("--profile", profile,
                  "robot profile YAML (feet, actuator limits, home pose, overrides; default: the --robot folder's)");
  if (with_fixed_base) cmd->add_flag("--fixed-base", fixed_base, "weld the root link to the ground");
  cmd->add_option("--foot-links", foot_links, "links carrying the contact spheres (default: all <sphere>s)")
      ->delimiter(',');
  cmd->add_option("--config", config, "parameter file (JSON or YAML) with groups contact, ground, limits, sim, ...");
  cmd->add_option("--set", sets, "override one parameter, e.g. --set contact.stiffness=2e6 (repeatable)");
  cmd->add_flag("--json", json, "print the result as JSON");
}

void RobotArgs::Bind(ConfigSet* set, PlantParams* p) const {
  set->Bind("contact", &p->contact);
  set->Bind("ground", &p->ground);
  set->Bind("limits", &p->limits);
  set->Bind("sim", &p->sim);
}

PlantParams RobotArgs::LoadTrotParams(const RobotDefaults& defaults, TrotPolicy* policy, TrotParams* trot) const {
  *trot = defaults.trot;
  ConfigSet set;
  set.Bind("trot", trot);
  set.Bind("wcpg", &policy->wcpg);
  set.Bind("gains", &policy->gains);
  return LoadParams(&set, defaults.plant);
}

PlantParams RobotArgs::LoadParams(ConfigSet* extra, const PlantParams& base) const {
  PlantParams p = base;
  ConfigSet local;
  ConfigSet* set = extra ? extra : &local;
  Bind(set, &p);
  const RobotProfile prof = Profile();
  if (!prof.overrides.empty()) {
    const Json bound = set->ToJson();
    std::vector<std::string> sets_here;
    for (const auto& entry : prof.overrides) {
      const std::string& key = entry.first;  // not a structured binding: the lambda below captures it
      const std::string& value = entry.second;
      const std::string group = key.substr(0, key.find('.'));
      Require(std::find(kParameterGroups.begin(), kParameterGroups.end(), group) != kParameterGroups.end(),
              [&] { return prof.source + ": overrides." + key + ": unknown parameter group '" + group + "'"; });
      if (bound.contains(group)) sets_here.push_back(key + "=" + value);
    }
    try {
      set->ApplySets(sets_here);
    } catch (const Error& e) {
      throw Error(prof.source + ": overrides: " + e.what());
    }
  }
  if (!config.empty()) set->LoadFile(config);
  set->ApplySets(sets);
  return p;
}

// Invalid UTF-8 (a file path, say) becomes U+FFFD instead of a nlohmann type error.
void PrintJson(const Json& j) { std::cout << j.dump(2, ' ', false, Json::error_handler_t::replace) << std::endl; }

}  // namespace gaitlab::cli
