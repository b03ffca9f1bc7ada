// Constants and angle helpers shared by every module (one copy; see STYLE: shared helpers live
// in lib/ once).
#pragma once

#include <cmath>

namespace gaitlab {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;

/// An angle or phase wrapped to [0, 2π) (rad).
inline double WrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a >= kTwoPi ? 0.0 : a;
}

/// An angle wrapped to (−π, π] (rad), through WrapTwoPi.
inline double WrapPi(double a) {
  a = WrapTwoPi(a + kPi) - kPi;
  return a == -kPi ? kPi : a;
}

}  // namespace gaitlab
