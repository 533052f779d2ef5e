#pragma once

#include <vector>

namespace guidedrl {

// The last `length` values of each of several signals, written into an observation newest first,
// signal after signal: [s0(t), s0(t-1), ..., s1(t), s1(t-1), ...].
class ObservationHistory {
 public:
  ObservationHistory(int signals, int length)
      : signals_(signals), length_(length), values_(static_cast<size_t>(signals) * length) {}

  int size() const { return signals_ * length_; }

  // Clears the history and sets the current values (older entries are zero).
  void reset(const double* current) {
    std::fill(values_.begin(), values_.end(), 0.0);
    head_ = 0;
    for (int s = 0; s < signals_; ++s) values_[s * length_] = current[s];
  }

  void push(const double* current) {
    head_ = (head_ + length_ - 1) % length_;
    for (int s = 0; s < signals_; ++s) values_[s * length_ + head_] = current[s];
  }

  void write(float* out) const {
    for (int s = 0; s < signals_; ++s) {
      const double* row = &values_[static_cast<size_t>(s) * length_];
      for (int j = 0; j < length_; ++j) *out++ = static_cast<float>(row[(head_ + j) % length_]);
    }
  }

 private:
  int signals_, length_;
  int head_ = 0;
  std::vector<double> values_;
};

}  // namespace guidedrl
