// Typed JSON reads that name the culprit, and Eigen <-> JSON conversions.
//
// Every reader of a gaitlab file (policies, checkpoints, speed models, gait tables) reads through
// these, so a bad file ends in one line such as
//   "model.json: groups[2].gp.outputs[0].alpha must be a list of numbers"
// `where` is the path of the object being read (file name and the keys down to it); getters
// append ".key".  Sizes are bounded (`max_size`) so a hostile file cannot request gigabytes.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "lib/error.h"
#include "lib/io.h"

namespace gaitlab {

using Json = nlohmann::json;

/// Largest array a reader accepts unless told otherwise (elements).
constexpr size_t kJsonMaxArray = 1u << 20;

/// j[key]; throws naming where.key if j is not an object or has no such key.
inline const Json& JsonField(const Json& j, const std::string& key, const std::string& where) {
  if (!j.is_object()) throw Error(where + " must be an object");
  auto it = j.find(key);
  if (it == j.end()) throw Error(where + "." + key + " is missing");
  return *it;
}

/// A finite number.
inline double JsonNumber(const Json& j, const std::string& key, const std::string& where) {
  const Json& v = JsonField(j, key, where);
  if (!v.is_number()) throw Error(where + "." + key + " must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Error(where + "." + key + " must be finite");
  return x;
}

/// An integer in [lo, hi] (the whole int range by default).
inline int JsonInt(const Json& j, const std::string& key, const std::string& where,
                   long long lo = std::numeric_limits<int>::min(), long long hi = std::numeric_limits<int>::max()) {
  const Json& v = JsonField(j, key, where);
  if (!v.is_number_integer()) throw Error(where + "." + key + " must be an integer");
  const bool is_unsigned = v.is_number_unsigned();
  const long long x = is_unsigned ? 0 : v.get<long long>();
  if ((is_unsigned && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)) || (!is_unsigned && (x < lo || x > hi)))
    throw Error(where + "." + key + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return is_unsigned ? static_cast<int>(v.get<unsigned long long>()) : static_cast<int>(x);
}

inline bool JsonBool(const Json& j, const std::string& key, const std::string& where) {
  const Json& v = JsonField(j, key, where);
  if (!v.is_boolean()) throw Error(where + "." + key + " must be true or false");
  return v.get<bool>();
}

inline std::string JsonString(const Json& j, const std::string& key, const std::string& where) {
  const Json& v = JsonField(j, key, where);
  if (!v.is_string()) throw Error(where + "." + key + " must be a string");
  return v.get<std::string>();
}

/// A list of finite numbers of at most max_size elements; `a` itself is the list, named `where`.
inline std::vector<double> JsonToNumbers(const Json& a, const std::string& where, size_t max_size = kJsonMaxArray) {
  if (!a.is_array()) throw Error(where + " must be a list of numbers");
  if (a.size() > max_size) throw Error(where + " has " + std::to_string(a.size()) + " elements, at most " + std::to_string(max_size) + " allowed");
  std::vector<double> out;
  out.reserve(a.size());
  for (const Json& x : a) {
    if (!x.is_number()) throw Error(where + " must be a list of numbers");
    const double v = x.get<double>();
    if (!std::isfinite(v)) throw Error(where + " must hold finite numbers");
    out.push_back(v);
  }
  return out;
}

/// j[key] as a list of finite numbers.
inline std::vector<double> JsonNumbers(const Json& j, const std::string& key, const std::string& where,
                                       size_t max_size = kJsonMaxArray) {
  return JsonToNumbers(JsonField(j, key, where), where + "." + key, max_size);
}

/// The JSON document in the file at `path`; throws Error naming the file if it cannot be read or
/// parsed.
inline Json ReadJsonFile(const std::string& path) {
  const std::string text = ReadFile(path);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": " + e.what());
  }
}

/// A number for a JSON report: itself when finite, null otherwise (JSON has no NaN or inf).
inline Json JsonFiniteOrNull(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

/// Eigen vector <-> JSON list.
inline Json ToJson(const Eigen::VectorXd& v) { return Json(std::vector<double>(v.data(), v.data() + v.size())); }
inline Eigen::VectorXd JsonToVector(const Json& a, const std::string& where, size_t max_size = kJsonMaxArray) {
  const std::vector<double> x = JsonToNumbers(a, where, max_size);
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

/// Eigen matrix <-> JSON list of rows (all rows of one length).
inline Json ToJson(const Eigen::MatrixXd& m) {
  Json a = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) a.push_back(ToJson(Eigen::VectorXd(m.row(r).transpose())));
  return a;
}
inline Eigen::MatrixXd JsonToMatrix(const Json& a, const std::string& where, size_t max_size = kJsonMaxArray) {
  if (!a.is_array()) throw Error(where + " must be a list of rows");
  if (a.size() > max_size) throw Error(where + " has too many rows (" + std::to_string(a.size()) + ")");
  const Eigen::Index rows = static_cast<Eigen::Index>(a.size());
  Eigen::MatrixXd m;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const Eigen::VectorXd row = JsonToVector(a[r], where + "[" + std::to_string(r) + "]", max_size);
    if (r == 0) m.resize(rows, row.size());
    if (row.size() != m.cols()) throw Error(where + " has rows of different lengths");
    if (static_cast<size_t>(rows) * static_cast<size_t>(m.cols()) > max_size) throw Error(where + " is too large");
    m.row(r) = row.transpose();
  }
  return m;
}

}  // namespace gaitlab
