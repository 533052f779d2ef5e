#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace guidedrl {

// Progress of a long loop: a live bar when stderr is a terminal, otherwise one log line every
// `log_interval` seconds (so batch logs stay readable).
class Progress {
 public:
  Progress(std::string label, long total, double log_interval_seconds = 30.0);
  ~Progress();

  // Reports that `done` of `total` units are finished; `status` is shown after the bar.
  void update(long done, const std::string& status = "");
  // Ends the bar line (called by the destructor too).
  void finish();

 private:
  std::string label_;
  long total_;
  double log_interval_;
  bool terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_log_;
};

// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace guidedrl
