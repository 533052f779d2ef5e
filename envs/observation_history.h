#pragma once

#include <algorithm>
#include <vector>

namespace guidedrl {

// The last `length` values of each of several signals, written into an observation newest first,
// signal after signal: [s0(t), s0(t-1), ..., s1(t), s1(t-1), ...].
// Each signal's ring is stored twice in a row, so the newest-first window is always contiguous
// and writing the observation is a plain copy (this runs every env step).
class ObservationHistory {
 public:
  ObservationHistory(int signals, int length)
      : signals_(signals), length_(length), values_(static_cast<size_t>(signals) * 2 * length) {}

  int size() const { return signals_ * length_; }

  // Clears the history and sets the current values (older entries are zero).
  void reset(const double* current) {
    std::fill(values_.begin(), values_.end(), 0.0f);
    head_ = 0;
    for (int s = 0; s < signals_; ++s) set(s, 0, current[s]);
  }

  void push(const double* current) {
    head_ = head_ == 0 ? length_ - 1 : head_ - 1;
    for (int s = 0; s < signals_; ++s) set(s, head_, current[s]);
  }

  void write(float* out) const {
    for (int s = 0; s < signals_; ++s) {
      const float* window = &values_[static_cast<size_t>(s) * 2 * length_ + head_];
      out = std::copy(window, window + length_, out);
    }
  }

 private:
  void set(int signal, int slot, double value) {
    float* ring = &values_[static_cast<size_t>(signal) * 2 * length_];
    ring[slot] = ring[slot + length_] = static_cast<float>(value);
  }

  int signals_, length_;
  int head_ = 0;
  std::vector<float> values_;
};

}  // namespace guidedrl
