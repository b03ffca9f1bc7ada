// Constants and angle helpers shared by every module (one copy; see STYLE: shared helpers live
// in lib/ once).
#pragma once

#include <cmath>

namespace gaitlab {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;

/// An angle or phase wrapped to [0, 2π) (rad).
inline double WrapTwoPi(double a) {
  // Within (-4 pi, 4 pi) one subtraction or addition of 2 pi is exact (Sterbenz) and equals
  // std::fmod's exact remainder bit for bit; fmod only beyond (it costs ~10x more).
  if (a >= 0 && a < kTwoPi) return a;
  if (a >= kTwoPi && a < 2 * kTwoPi) a -= kTwoPi;
  else if (a < -kTwoPi && a > -2 * kTwoPi) a += kTwoPi;
  else if (!(a < 0 && a >= -kTwoPi)) a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a >= kTwoPi ? 0.0 : a;
}

/// An angle wrapped to (−π, π] (rad), through WrapTwoPi.
inline double WrapPi(double a) {
  a = WrapTwoPi(a + kPi) - kPi;
  return a == -kPi ? kPi : a;
}

/// x rounded to 3 significant figures: the nearest double to the 3-digit decimal (0, inf and NaN
/// are returned as they are).
inline double RoundSignificant3(double x) {
  if (x == 0 || !std::isfinite(x)) return x;
  const int e = static_cast<int>(std::floor(std::log10(std::abs(x)))) - 2;
  // Scale by an exact power of ten (10^e for e < 0 is not a double, 10^-e is).
  if (e >= 0) {
    const double scale = std::pow(10.0, e);
    return std::round(x / scale) * scale;
  }
  const double scale = std::pow(10.0, -e);
  return std::round(x * scale) / scale;
}

}  // namespace gaitlab
