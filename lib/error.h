// Error types shared by every module.
//
// Bad user input (files, names, parameter values) throws gaitlab::Error with a message that
// names the culprit (file, link, joint, field).  Numerical outcomes that a caller must handle
// (a diverged simulation, a fall) are *not* exceptions: they come back in result structs.
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>

namespace gaitlab {

/// User-facing error: the message is one line that names what was wrong.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Throws Error(message) unless `condition` holds.
inline void Require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

/// The same for a literal: no std::string is built (nor allocated) while the condition holds.
inline void Require(bool condition, const char* message) {
  if (!condition) throw Error(message);
}

/// Throws Error(make_message()) unless `condition` holds: the message is built only on failure.
/// Use it where the check runs per link, per element or per tick, so that a valid input never
/// pays for string building: `Require(ok, [&] { return "link '" + name + "' ..."; });`.
template <class MakeMessage,
          class = std::enable_if_t<std::is_invocable_r_v<std::string, MakeMessage&>>>
void Require(bool condition, MakeMessage&& make_message) {
  if (!condition) throw Error(make_message());
}

/// For IsValid(std::string* why) implementations: stores `message` in *why (when given) and
/// returns false, so a check reads `if (bad) return Fail(why, "group.field must be ...");`.
inline bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace gaitlab
