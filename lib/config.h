// Parameter groups: plain structs with documented defaults, read from JSON/YAML and `--set`.
//
// Every tunable group is a struct with in-class defaults, one documented line per field, a
// `VisitFields(visitor)` listing its fields, and `bool IsValid(std::string* why) const`.
// The helpers here give each such struct, with no per-struct code:
//   * ToJson / FromJson (unknown keys and wrong types are errors naming `group.field`),
//   * ApplyOverride("field", "text") for the CLI's `--set group.field=value`,
//   * a ConfigSet that binds several groups by name and loads a whole file.
//
// A visitor is called as `v(name, field_reference, doc)` for double, int, bool, std::string and
// std::vector<double> fields.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lib/error.h"

namespace gaitlab {

using Json = nlohmann::json;

namespace config_detail {
double ParseDouble(const std::string& text, const std::string& where);
long ParseInt(const std::string& text, const std::string& where);
bool ParseBool(const std::string& text, const std::string& where);
std::vector<double> ParseDoubleList(const std::string& text, const std::string& where);
void CheckFinite(double value, const std::string& where);

struct ToJsonVisitor {
  Json* out;
  template <class T>
  void operator()(const char* name, const T& value, const char* /*doc*/) {
    (*out)[name] = value;
  }
};

struct FromJsonVisitor {
  const Json* in;
  std::string group;
  std::vector<std::string>* seen;
  template <class T>
  void operator()(const char* name, T& value, const char* /*doc*/) {
    auto it = in->find(name);
    if (it == in->end()) return;
    seen->push_back(name);
    const std::string where = group + "." + name;
    try {
      if constexpr (std::is_same_v<T, double>) {
        Require(it->is_number(), "parameter " + where + " must be a number");
        value = it->template get<double>();
        CheckFinite(value, where);
      } else if constexpr (std::is_same_v<T, int>) {
        Require(it->is_number_integer(), "parameter " + where + " must be an integer");
        const long long x = it->template get<long long>();
        Require(x >= std::numeric_limits<int>::min() && x <= std::numeric_limits<int>::max() &&
                    !(it->is_number_unsigned() && it->template get<unsigned long long>() >
                                                      static_cast<unsigned long long>(std::numeric_limits<int>::max())),
                "parameter " + where + " is out of the integer range");
        value = static_cast<int>(x);
      } else if constexpr (std::is_same_v<T, bool>) {
        Require(it->is_boolean(), "parameter " + where + " must be true or false");
        value = it->template get<bool>();
      } else if constexpr (std::is_same_v<T, std::string>) {
        Require(it->is_string(), "parameter " + where + " must be a string");
        value = it->template get<std::string>();
      } else {
        Require(it->is_array(), "parameter " + where + " must be a list of numbers");
        value.clear();
        for (const auto& x : *it) {
          Require(x.is_number(), "parameter " + where + " must be a list of numbers");
          value.push_back(x.template get<double>());
          CheckFinite(value.back(), where);
        }
      }
    } catch (const nlohmann::json::exception& e) {
      throw Error("parameter " + where + ": " + e.what());
    }
  }
};

struct OverrideVisitor {
  std::string field, text, where;
  bool found = false;
  template <class T>
  void operator()(const char* name, T& value, const char* /*doc*/) {
    if (field != name) return;
    found = true;
    if constexpr (std::is_same_v<T, double>) {
      value = ParseDouble(text, where);
    } else if constexpr (std::is_same_v<T, int>) {
      const long x = ParseInt(text, where);
      Require(x >= std::numeric_limits<int>::min() && x <= std::numeric_limits<int>::max(),
              "parameter " + where + ": '" + text + "' is out of the integer range");
      value = static_cast<int>(x);
    } else if constexpr (std::is_same_v<T, bool>) {
      value = ParseBool(text, where);
    } else if constexpr (std::is_same_v<T, std::string>) {
      value = text;
    } else {
      value = ParseDoubleList(text, where);
    }
  }
};

struct DocVisitor {
  std::string group;
  std::vector<std::string>* lines;
  template <class T>
  void operator()(const char* name, const T& value, const char* doc) {
    Json j = value;
    lines->push_back(group + "." + name + " = " + j.dump() + "  — " + doc);
  }
};
}  // namespace config_detail

/// Throws Error with p.IsValid()'s reason (prefixed by `context`) unless p is valid.
template <class Params>
void RequireValid(const Params& p, const std::string& context = "") {
  std::string why;
  if (!p.IsValid(&why)) throw Error(context.empty() ? why : context + ": " + why);
}

/// Serialises a parameter struct (every field, defaults included).
template <class Params>
Json ToJson(const Params& p) {
  Json out = Json::object();
  config_detail::ToJsonVisitor v{&out};
  const_cast<Params&>(p).VisitFields(v);
  return out;
}

/// Reads the fields present in `j` into `p`; unknown keys are errors naming `group.key`.
/// Validates the result with p.IsValid().
template <class Params>
void FromJson(const Json& j, const std::string& group, Params* target) {
  Require(j.is_object(), "parameter group '" + group + "' must be an object");
  Params copy = *target;  // *target changes only if everything is valid
  Params* p = &copy;
  std::vector<std::string> seen;
  config_detail::FromJsonVisitor v{&j, group, &seen};
  p->VisitFields(v);
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const auto& s : seen) known |= (s == it.key());
    Require(known, "unknown parameter " + group + "." + it.key());
  }
  std::string why;
  const bool valid = p->IsValid(&why);  // before building the message: argument order is unspecified
  Require(valid, "invalid parameters in group '" + group + "': " + why);
  *target = copy;
}

/// Sets one field from text, as `--set group.field=text` does; validates the struct.
template <class Params>
void ApplyOverride(const std::string& group, const std::string& field, const std::string& text,
                   Params* target) {
  Params copy = *target;  // *target changes only if the result is valid
  Params* p = &copy;
  config_detail::OverrideVisitor v{field, text, group + "." + field};
  p->VisitFields(v);
  Require(v.found, "unknown parameter " + group + "." + field);
  std::string why;
  const bool valid = p->IsValid(&why);
  Require(valid, "invalid value for " + group + "." + field + ": " + why);
  *target = copy;
}

/// Sets one field from text without validating the struct (for batches of overrides whose
/// fields constrain each other, e.g. dynamic <= static friction: validate after the batch).
template <class Params>
void ApplyOverrideUnchecked(const std::string& group, const std::string& field, const std::string& text,
                            Params* p) {
  config_detail::OverrideVisitor v{field, text, group + "." + field};
  p->VisitFields(v);
  Require(v.found, "unknown parameter " + group + "." + field);
}

/// One "group.field = default — doc" line per field, for --help texts and docs.
template <class Params>
std::vector<std::string> DescribeFields(const std::string& group, const Params& p) {
  std::vector<std::string> lines;
  config_detail::DocVisitor v{group, &lines};
  const_cast<Params&>(p).VisitFields(v);
  return lines;
}

/// Most nodes a YAML config may expand to (aliases counted at every use): a real config has a
/// few hundred; the bound stops an alias bomb (a few hundred bytes that expand to billions of
/// nodes) with an error instead of exhausting memory.
constexpr long kMaxYamlNodes = 100000;
/// Deepest nesting of maps and sequences a config may have (real ones: 2-3 levels).
constexpr int kMaxConfigDepth = 64;

/// Reads a JSON (.json) or YAML (.yaml/.yml) file (at most kMaxInputBytes) into JSON. Errors
/// name the file.
Json ReadConfigFile(const std::string& path);
/// Same, from text (`source` names it in errors; `yaml` picks the syntax).
Json ParseConfigText(const std::string& text, const std::string& source, bool yaml);

/// A set of named parameter groups, bound to structs owned by the caller.
class ConfigSet {
 public:
  template <class Params>
  void Bind(const std::string& group, Params* p) {
    Entry e;
    e.from_json = [group, p](const Json& j) { FromJson(j, group, p); };
    e.to_json = [p]() { return gaitlab::ToJson(*p); };
    e.override_unchecked = [group, p](const std::string& f, const std::string& t) {
      ApplyOverrideUnchecked(group, f, t, p);
    };
    e.validate = [group, p]() { RequireValid(*p, "invalid parameters in group '" + group + "'"); };
    e.snapshot = [p]() {
      auto saved = std::make_shared<Params>(*p);
      return std::function<void()>([p, saved]() { *p = *saved; });
    };
    e.describe = [group, p]() { return DescribeFields(group, *p); };
    entries_[group] = std::move(e);
  }

  /// Loads a file: a JSON/YAML object whose keys are group names. Unknown groups are errors.
  void LoadFile(const std::string& path);
  /// Loads an already-parsed object of groups.
  void Load(const Json& j, const std::string& source);
  /// Applies "group.field=value" and validates the group (ApplySets of one assignment).
  void ApplySet(const std::string& assignment);
  /// Applies several assignments, then validates each group they touched (so that fields that
  /// constrain each other can be set together); on error no group is changed.
  void ApplySets(const std::vector<std::string>& assignments);
  Json ToJson() const;
  std::vector<std::string> Describe() const;

 private:
  struct Entry {
    std::function<void(const Json&)> from_json;
    std::function<Json()> to_json;
    std::function<void(const std::string&, const std::string&)> override_unchecked;
    std::function<void()> validate;
    std::function<std::function<void()>()> snapshot;  ///< returns a function restoring the group
    std::function<std::vector<std::string>()> describe;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace gaitlab
