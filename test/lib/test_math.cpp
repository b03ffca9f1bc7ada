// lib/math.h: RoundSignificant3 against the decimal it names (parsed by strtod, an independent
// rounding of the same text), and the angle wrappers' ranges.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "lib/math.h"

namespace gaitlab {
namespace {

TEST(Math, RoundSignificant3IsTheNearestThreeDigitDecimal) {
  // Each x printed with 3 significant digits (printf rounds the exact binary value) and read
  // back is the double RoundSignificant3 must return.
  const double xs[] = {1.0000419167252663, 0.99997904229622325, 2000.497, 0.0061, 12.25e-7, 3.14159e5,
                       -7.777, 0.000123456, 999.6, 84.756, 1e-12, 6.02e23};
  for (double x : xs) {
    char text[64];
    std::snprintf(text, sizeof text, "%.2e", x);
    EXPECT_EQ(RoundSignificant3(x), std::strtod(text, nullptr)) << x;
  }
  EXPECT_EQ(RoundSignificant3(1.0000419167252663), 1.0);  // a reference's own factor is exactly 1
  EXPECT_EQ(RoundSignificant3(0.0), 0.0);
  EXPECT_TRUE(std::isinf(RoundSignificant3(INFINITY)));
  EXPECT_TRUE(std::isnan(RoundSignificant3(NAN)));
}

TEST(Math, WrapsStayInRange) {
  for (double a : {-100.0, -kPi, -1e-300, 0.0, kPi, kTwoPi, 7.0, 1e6}) {
    const double w = WrapTwoPi(a), p = WrapPi(a);
    EXPECT_GE(w, 0);
    EXPECT_LT(w, kTwoPi);
    EXPECT_GT(p, -kPi);
    EXPECT_LE(p, kPi);
    EXPECT_NEAR(std::remainder(w - a, kTwoPi), 0, 1e-9);
  }
}

TEST(Math, WrapTwoPiIsTheExactRemainder) {
  // The fast path (one exact subtraction or addition of 2 pi within (-4 pi, 4 pi)) against the
  // exact remainder std::fmod computes, shifted into [0, 2 pi) the same way.
  auto reference = [](double a) {
    a = std::fmod(a, kTwoPi);
    if (a < 0) a += kTwoPi;
    return a >= kTwoPi ? 0.0 : a;
  };
  const double edges[] = {-2 * kTwoPi, -kTwoPi, -kPi, -1e-300, 0.0, kTwoPi, 2 * kTwoPi,
                          std::nextafter(kTwoPi, 0.0), std::nextafter(2 * kTwoPi, 0.0),
                          std::nextafter(-kTwoPi, 0.0), std::nextafter(-2 * kTwoPi, 0.0)};
  for (double a : edges) EXPECT_EQ(WrapTwoPi(a), reference(a)) << a;
  unsigned x = 12345;
  for (int i = 0; i < 100000; ++i) {
    x = x * 1664525u + 1013904223u;
    const double a = (double(x) / 4294967296.0 - 0.5) * 6 * kTwoPi;  // (-3, 3) turns
    ASSERT_EQ(WrapTwoPi(a), reference(a)) << a;
  }
  EXPECT_TRUE(std::isnan(WrapTwoPi(NAN)));
}

}  // namespace
}  // namespace gaitlab
