#include "learn/cli/common.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace gaitlab::cli {

std::string DataDir() {
  if (const char* d = std::getenv("GAITLAB_DATA")) return d;
  return GAITLAB_DATA_DIR;
}

std::string DefaultUrdf() { return DataDir() + "/robots/hyq/hyq.urdf"; }

void RobotArgs::AddTo(CLI::App* cmd, bool with_fixed_base) {
  cmd->add_option("--urdf", urdf, "robot URDF file (default: built-in HyQ, data/robots/hyq/hyq.urdf)");
  if (with_fixed_base) cmd->add_flag("--fixed-base", fixed_base, "weld the root link to the ground");
  cmd->add_option("--foot-links", foot_links, "links carrying the contact spheres (default: all <sphere>s)")
      ->delimiter(',');
  cmd->add_option("--config", config, "parameter file (JSON or YAML) with groups contact, ground, limits, sim, ...");
  cmd->add_option("--set", sets, "override one parameter, e.g. --set contact.stiffness=2e6 (repeatable)");
  cmd->add_flag("--json", json, "print the result as JSON");
}

std::shared_ptr<const RobotModel> RobotArgs::LoadModel() const {
  ModelOptions opt;
  opt.fixed_base = fixed_base;
  opt.foot_links = foot_links;
  return std::make_shared<const RobotModel>(LoadUrdf(urdf.empty() ? DefaultUrdf() : urdf, opt));
}

void RobotArgs::Bind(ConfigSet* set, PlantParams* p) const {
  set->Bind("contact", &p->contact);
  set->Bind("ground", &p->ground);
  set->Bind("limits", &p->limits);
  set->Bind("sim", &p->sim);
}

PlantParams RobotArgs::LoadParams(ConfigSet* extra) const {
  PlantParams p;
  ConfigSet local;
  ConfigSet* set = extra ? extra : &local;
  Bind(set, &p);
  if (!config.empty()) set->LoadFile(config);
  set->ApplySets(sets);
  return p;
}

std::vector<double> ParseSpeedList(const std::string& text, const std::string& option) {
  auto number = [&](const std::string& t) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(used == t.size() && !t.empty() && std::isfinite(x), option + ": '" + t + "' is not a number");
    return x;
  };
  std::vector<double> v;
  const size_t c1 = text.find(':');
  if (c1 != std::string::npos) {
    const size_t c2 = text.find(':', c1 + 1);
    Require(c2 != std::string::npos, option + ": expected FIRST:LAST:STEP, got '" + text + "'");
    const double a = number(text.substr(0, c1)), b = number(text.substr(c1 + 1, c2 - c1 - 1)),
                 step = number(text.substr(c2 + 1));
    Require(step > 0, option + ": STEP must be > 0");
    Require(b >= a, option + ": LAST must be >= FIRST");
    const int n = static_cast<int>(std::floor((b - a) / step + 1e-9));
    Require(n < 10000, option + ": too many speeds");
    for (int i = 0; i <= n; ++i) v.push_back(std::round((a + i * step) * 1e9) / 1e9);
  } else {
    size_t start = 0;
    while (start <= text.size()) {
      const size_t comma = text.find(',', start);
      v.push_back(number(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  for (size_t i = 0; i < v.size(); ++i) {
    Require(v[i] >= 0 && v[i] <= 3, option + ": speed " + std::to_string(v[i]) + " is outside [0, 3] m/s");
    Require(i == 0 || v[i] > v[i - 1], option + ": speeds must be ascending and distinct");
  }
  return v;
}

std::string SpeedDir(const std::string& root, double speed) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/speed_%.2f", speed);
  return root + buf;
}

// Invalid UTF-8 (a file path, say) becomes U+FFFD instead of a nlohmann type error.
void PrintJson(const Json& j) { std::cout << j.dump(2, ' ', false, Json::error_handler_t::replace) << std::endl; }

}  // namespace gaitlab::cli
