#include "experiments/response_metrics.h"

#include <algorithm>
#include <cmath>

#include "core/env.h"

namespace guidedrl {

const std::vector<std::string>& ResponseMetrics::names() {
  static const std::vector<std::string> keys = {"peak_displacement",
                                                "rms_displacement",
                                                "peak_velocity",
                                                "rms_velocity",
                                                "peak_abs_acceleration",
                                                "rms_abs_acceleration",
                                                "peak_force",
                                                "rms_force",
                                                "steps"};
  return keys;
}

Json ResponseMetrics::to_json() const {
  return {{"peak_displacement", peak_displacement},
          {"rms_displacement", rms_displacement},
          {"peak_velocity", peak_velocity},
          {"rms_velocity", rms_velocity},
          {"peak_abs_acceleration", peak_abs_acceleration},
          {"rms_abs_acceleration", rms_abs_acceleration},
          {"peak_force", peak_force},
          {"rms_force", rms_force},
          {"steps", steps}};
}

ResponseAccumulator::ResponseAccumulator(const std::vector<std::string>& signal_names)
    : displacement_{signal_index(signal_names, "x", "response metrics")},
      velocity_{signal_index(signal_names, "v", "response metrics")},
      acceleration_{signal_index(signal_names, "abs_acc", "response metrics")},
      force_{signal_index(signal_names, "force", "response metrics")} {}

void ResponseAccumulator::add(const std::vector<double>& signals) {
  for (Channel* c : {&displacement_, &velocity_, &acceleration_, &force_}) {
    const double value = signals[c->index];
    // A NaN sample makes the peak NaN (std::max would skip it and hide the divergence).
    if (!(std::abs(value) <= c->peak)) c->peak = std::isnan(c->peak) ? c->peak : std::abs(value);
    c->sum_squares += value * value;
  }
  ++steps_;
}

ResponseMetrics ResponseAccumulator::finish() const {
  const auto rms = [this](const Channel& c) {
    return steps_ == 0 ? 0.0 : std::sqrt(c.sum_squares / steps_);
  };
  ResponseMetrics m;
  m.peak_displacement = displacement_.peak, m.rms_displacement = rms(displacement_);
  m.peak_velocity = velocity_.peak, m.rms_velocity = rms(velocity_);
  m.peak_abs_acceleration = acceleration_.peak, m.rms_abs_acceleration = rms(acceleration_);
  m.peak_force = force_.peak, m.rms_force = rms(force_);
  m.steps = steps_;
  return m;
}

}  // namespace guidedrl
