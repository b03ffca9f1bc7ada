// Speed lists and per-speed folders.
#include "learn/speed_list.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "lib/error.h"
#include "lib/format.h"

namespace gaitlab {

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
  const std::string too_many = option + ": more than " + std::to_string(kMaxSpeeds) + " speeds";
  std::vector<double> v;
  const size_t c1 = text.find(':');
  if (c1 != std::string::npos) {
    const size_t c2 = text.find(':', c1 + 1);
    Require(c2 != std::string::npos, option + ": expected FIRST:LAST:STEP, got '" + text + "'");
    const double a = number(text.substr(0, c1)), b = number(text.substr(c1 + 1, c2 - c1 - 1)),
                 step = number(text.substr(c2 + 1));
    Require(step > 0, option + ": STEP must be > 0");
    Require(b >= a, option + ": LAST must be >= FIRST");
    // The count is bounded as a double, before it is converted: (LAST - FIRST) / 1e-9 overflows an int.
    const double steps = std::floor((b - a) / step + 1e-9);
    Require(steps < kMaxSpeeds, too_many + " (" + text + " gives " + FormatNumber(steps + 1) + ")");
    const int n = static_cast<int>(steps);
    for (int i = 0; i <= n; ++i) v.push_back(std::round((a + i * step) * 1e9) / 1e9);
  } else {
    size_t start = 0;
    while (start <= text.size()) {
      const size_t comma = text.find(',', start);
      Require(v.size() < static_cast<size_t>(kMaxSpeeds), too_many);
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

}  // namespace gaitlab
