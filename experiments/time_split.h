#pragma once

#include <chrono>

#include "core/config.h"

namespace guidedrl {

// Where a training run's time goes: gradient updates, action selection, environment steps, and
// everything else of its episodes (uncontrolled baseline, evaluation, checkpoints, logging).
struct TimeSplit {
  double update = 0, action = 0, env = 0, episodes = 0;  // seconds; `episodes` is the whole

  Json to_json(long env_steps, long updates) const {
    return {{"episodes_seconds", episodes},
            {"update_seconds", update},
            {"action_seconds", action},
            {"env_seconds", env},
            {"other_seconds", episodes - update - action - env},
            {"ms_per_update", updates > 0 ? 1e3 * update / updates : 0.0},
            {"env_steps_per_second", episodes > 0 ? env_steps / episodes : 0.0}};
  }
  void from_json(const Json& j) {
    episodes = j.value("episodes_seconds", 0.0);
    update = j.value("update_seconds", 0.0);
    action = j.value("action_seconds", 0.0);
    env = j.value("env_seconds", 0.0);
  }
};

// Adds the lifetime of the scope to `total` (seconds).
class ScopedTimer {
 public:
  explicit ScopedTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace guidedrl
