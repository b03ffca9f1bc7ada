#include "lib/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace gaitlab {

namespace {
std::string FormatSeconds(double s) {
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}
}  // namespace

Progress::Progress(std::string label, double total)
    : label_(std::move(label)), total_(std::max(total, 1e-12)), tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()), last_print_(start_ - std::chrono::hours(1)) {}

void Progress::Update(double done, const std::string& status) {
  const auto now = std::chrono::steady_clock::now();
  const double since_print = std::chrono::duration<double>(now - last_print_).count();
  if (since_print < (tty_ ? 0.2 : 5.0) && done < total_) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = std::clamp(done / total_, 0.0, 1.0);
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0;
  const int width = 30, filled = static_cast<int>(frac * width);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "%s%s [%s] %5.1f%% elapsed %s eta %s %s%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), 100 * frac, FormatSeconds(elapsed).c_str(), FormatSeconds(eta).c_str(),
               status.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::Finish(const std::string& status) {
  last_print_ = std::chrono::steady_clock::now() - std::chrono::hours(1);
  Update(total_, status);
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace gaitlab
