// Numbers in messages and reports.
#pragma once

#include <sstream>
#include <string>

namespace gaitlab {

/// `value` as iostream prints it with `precision` significant digits (6 by default: "0.25",
/// "1e+08"), for error messages and text reports.
inline std::string FormatNumber(double value, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << value;
  return s.str();
}

}  // namespace gaitlab
