#include "lib/config.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "lib/io.h"

namespace gaitlab {
namespace config_detail {

double ParseDouble(const std::string& text, const std::string& where) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  Require(end != begin && *end == '\0', [&] { return "parameter " + where + ": '" + text + "' is not a number"; });
  Require(errno == 0, [&] { return "parameter " + where + ": '" + text + "' is out of the double range"; });
  CheckFinite(v, where);
  return v;
}

long ParseInt(const std::string& text, const std::string& where) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(begin, &end, 10);
  Require(end != begin && *end == '\0', [&] { return "parameter " + where + ": '" + text + "' is not an integer"; });
  Require(errno == 0, [&] { return "parameter " + where + ": '" + text + "' is out of the integer range"; });
  return v;
}

bool ParseBool(const std::string& text, const std::string& where) {
  if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
  if (text == "false" || text == "0" || text == "off" || text == "no") return false;
  throw Error("parameter " + where + ": '" + text + "' is not true/false");
}

std::vector<double> ParseDoubleList(const std::string& text, const std::string& where) {
  std::vector<double> out;
  Require(text.empty() || text.back() != ',',
          [&] { return "parameter " + where + ": '" + text + "' ends with a comma"; });
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(ParseDouble(item, where));
  return out;
}

void CheckFinite(double value, const std::string& where) {
  Require(std::isfinite(value), "parameter " + where + " is not finite");
}

namespace {
// What a YAML -> JSON conversion may still spend: nodes (aliases counted at every use) and depth.
struct YamlBudget {
  long nodes_left = kMaxYamlNodes;
  int depth = 0;
};

Json YamlToJson(const YAML::Node& n, const std::string& path, YamlBudget* budget) {
  Require(--budget->nodes_left >= 0, [&] {
    return "config file '" + path + "' expands to more than " + std::to_string(kMaxYamlNodes) +
           " YAML nodes (an alias bomb?)";
  });
  Require(budget->depth < kMaxConfigDepth, [&] {
    return "config file '" + path + "' nests deeper than " + std::to_string(kMaxConfigDepth) + " levels";
  });
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted scalar stays a string
      if (s == "true" || s == "True") return true;
      if (s == "false" || s == "False") return false;
      char* end = nullptr;
      errno = 0;
      const long iv = std::strtol(s.c_str(), &end, 10);
      if (!s.empty() && *end == '\0' && errno == 0) return iv;  // else too long for an integer
      const double dv = std::strtod(s.c_str(), &end);
      if (!s.empty() && *end == '\0') return dv;
      return s;
    }
    case YAML::NodeType::Sequence: {
      Json a = Json::array();
      ++budget->depth;
      for (const auto& x : n) a.push_back(YamlToJson(x, path, budget));
      --budget->depth;
      return a;
    }
    case YAML::NodeType::Map: {
      Json o = Json::object();
      ++budget->depth;
      for (const auto& kv : n) o[kv.first.as<std::string>()] = YamlToJson(kv.second, path, budget);
      --budget->depth;
      return o;
    }
  }
  return nullptr;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace
}  // namespace config_detail

Json ReadConfigFile(const std::string& path) {
  const bool yaml = config_detail::EndsWith(path, ".yaml") || config_detail::EndsWith(path, ".yml");
  return ParseConfigText(ReadFile(path, "config file"), path, yaml);
}

Json ParseConfigText(const std::string& text, const std::string& source, bool yaml) {
  if (yaml) {
    try {
      config_detail::YamlBudget budget;
      return config_detail::YamlToJson(YAML::Load(text), source, &budget);
    } catch (const YAML::Exception& e) {
      throw Error("config file '" + source + "': " + e.what());
    }
  }
  try {
    // Depth bounded as for YAML; nlohmann's parser itself is not recursive.
    const Json::parser_callback_t depth_check = [&](int depth, Json::parse_event_t, Json&) {
      Require(depth <= kMaxConfigDepth, [&] {
        return "config file '" + source + "' nests deeper than " + std::to_string(kMaxConfigDepth) + " levels";
      });
      return true;
    };
    return Json::parse(text, depth_check);
  } catch (const nlohmann::json::exception& e) {
    throw Error("config file '" + source + "': " + e.what());
  }
}

void ConfigSet::LoadFile(const std::string& path) { Load(ReadConfigFile(path), path); }

void ConfigSet::Load(const Json& j, const std::string& source) {
  Require(j.is_object(), "config '" + source + "' must be an object of parameter groups");
  for (auto it = j.begin(); it != j.end(); ++it) {
    auto e = entries_.find(it.key());
    Require(e != entries_.end(), "config '" + source + "': unknown parameter group '" + it.key() + "'");
    e->second.from_json(it.value());
  }
}

void ConfigSet::ApplySet(const std::string& assignment) { ApplySets({assignment}); }

void ConfigSet::ApplySets(const std::vector<std::string>& assignments) {
  std::map<std::string, std::function<void()>> restore;
  try {
    for (const auto& a : assignments) {
      const auto eq = a.find('=');
      const auto dot = a.find('.');
      Require(eq != std::string::npos && dot != std::string::npos && dot < eq,
              "--set expects group.field=value, got '" + a + "'");
      const std::string group = a.substr(0, dot);
      auto e = entries_.find(group);
      Require(e != entries_.end(), "--set: unknown parameter group '" + group + "'");
      if (!restore.count(group)) restore[group] = e->second.snapshot();
      e->second.override_unchecked(a.substr(dot + 1, eq - dot - 1), a.substr(eq + 1));
    }
    for (const auto& [group, r] : restore) entries_.at(group).validate();
  } catch (...) {
    for (auto& [group, r] : restore) r();
    throw;
  }
}

Json ConfigSet::ToJson() const {
  Json out = Json::object();
  for (const auto& [name, e] : entries_) out[name] = e.to_json();
  return out;
}

std::vector<std::string> ConfigSet::Describe() const {
  std::vector<std::string> lines;
  for (const auto& [name, e] : entries_) {
    auto l = e.describe();
    lines.insert(lines.end(), l.begin(), l.end());
  }
  return lines;
}

}  // namespace gaitlab
