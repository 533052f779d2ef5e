#pragma once

#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// Peak and RMS of the structural response over an episode, taken at the control-step ends
// (structural-control benchmark practice; domain.md "Evaluation criteria").
struct ResponseMetrics {
  double peak_displacement = 0, rms_displacement = 0;
  double peak_velocity = 0, rms_velocity = 0;
  double peak_abs_acceleration = 0, rms_abs_acceleration = 0;
  double peak_force = 0, rms_force = 0;
  int steps = 0;

  Json to_json() const;
  static const std::vector<std::string>& names();  // the keys of to_json(), in order
};

// Accumulates ResponseMetrics from an env's step signals (found by name: x, v, abs_acc, force).
class ResponseAccumulator {
 public:
  explicit ResponseAccumulator(const std::vector<std::string>& signal_names);
  void add(const std::vector<double>& signals);
  ResponseMetrics finish() const;

 private:
  struct Channel {
    int index;
    double peak = 0, sum_squares = 0;
  };
  Channel displacement_, velocity_, acceleration_, force_;
  int steps_ = 0;
};

}  // namespace guidedrl
