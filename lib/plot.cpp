#include "lib/plot.h"

#include <cstdio>
#include <cstdlib>

namespace gaitlab {

namespace {
// Single-quotes a string for /bin/sh.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

std::string RunGnuplot(const std::string& script_path) {
  const size_t slash = script_path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : script_path.substr(0, slash);
  const std::string name = slash == std::string::npos ? script_path : script_path.substr(slash + 1);
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "gaitlab: warning: gnuplot not found: no PNGs (data and %s are written)\n",
                 script_path.c_str());
    return "gnuplot not found";
  }
  const std::string cmd =
      "cd " + ShellQuote(dir) + " && gnuplot " + ShellQuote(name) + " >" + ShellQuote(name + ".log") + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "gaitlab: warning: gnuplot failed on %s (see %s.log)\n", script_path.c_str(),
                 script_path.c_str());
    return "gnuplot failed (see " + script_path + ".log)";
  }
  return "ok";
}

}  // namespace gaitlab
