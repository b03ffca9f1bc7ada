// A one-line terminal progress bar with rate and ETA (stderr; plain lines when not a TTY).
#pragma once

#include <chrono>
#include <string>

namespace gaitlab {

class Progress {
 public:
  /// `total` units of work; `label` is printed before the bar.
  Progress(std::string label, double total);
  /// Reports `done` units finished and an optional status text (e.g. the current cost).
  void Update(double done, const std::string& status = "");
  /// Prints the final line and a newline.
  void Finish(const std::string& status = "");

 private:
  std::string label_;
  double total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace gaitlab
