// Running gnuplot on a script the program wrote (plots are optional: a missing or failing gnuplot
// is reported, never an error, and the data files stay for plotting later).
#pragma once

#include <string>

namespace gaitlab {

/// Runs `gnuplot <script>` in the script's folder, its messages into <script>.log.  Returns "ok",
/// "gnuplot not found" or "gnuplot failed (see <log>)"; prints a warning on stderr unless "ok".
std::string RunGnuplot(const std::string& script_path);

}  // namespace gaitlab
