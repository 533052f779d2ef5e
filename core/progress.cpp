#include "core/progress.h"

#include <fmt/format.h>
#include <unistd.h>

namespace guidedrl {

std::string format_duration(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

Progress::Progress(std::string label, long total, double log_interval_seconds)
    : label_(std::move(label)),
      total_(total),
      log_interval_(log_interval_seconds),
      terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_log_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(long done, const std::string& status) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = total_ > 0 ? static_cast<double>(done) / total_ : 0.0;
  const std::string eta =
      done > 0 && done < total_ ? format_duration(elapsed * (total_ - done) / done) : "-";
  if (terminal_) {
    constexpr int kWidth = 28;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r\033[K%s [%s%s] %ld/%ld  %s  eta %s  %s", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(), done,
                 total_, format_duration(elapsed).c_str(), eta.c_str(), status.c_str());
    std::fflush(stderr);
    return;
  }
  if (std::chrono::duration<double>(now - last_log_).count() >= log_interval_ || done == total_) {
    last_log_ = now;
    std::fprintf(stderr, "%s: %ld/%ld (%.0f%%) elapsed %s eta %s %s\n", label_.c_str(), done,
                 total_, 100.0 * fraction, format_duration(elapsed).c_str(), eta.c_str(),
                 status.c_str());
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (terminal_) std::fprintf(stderr, "\n");
}

}  // namespace guidedrl
