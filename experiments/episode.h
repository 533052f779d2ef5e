#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/env.h"
#include "experiments/response_metrics.h"

namespace guidedrl {

// The signals of every step of an episode (rows aligned with Env::signal_names()).
struct Timeseries {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;

  // CSV with the given columns (all when empty), full double precision.
  std::string to_csv(const std::vector<std::string>& columns = {}) const;
};

struct EpisodeResult {
  ResponseMetrics response;
  double total_cost = 0.0;
  bool terminated = false;
  std::string termination_reason;
  Json episode_info;
};

// Chooses the RL part of the action from an observation.
using ActionFunction = std::function<void(const std::vector<float>& observation, float* action)>;

// `columns`, then the env's signals beyond the ones every env reports (required_signals(): a
// building's floors and actuators), for time series that show the whole structure.
std::vector<std::string> with_env_signals(std::vector<std::string> columns, const Env& env);

// The zero action: the env's prior alone (uncontrolled with a zero prior).
ActionFunction zero_action();

// Runs one episode from reset(seed) to termination or the time limit.
EpisodeResult run_episode(Env& env, uint64_t seed, const ActionFunction& act,
                          Timeseries* timeseries = nullptr);

}  // namespace guidedrl
