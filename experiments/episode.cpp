#include "experiments/episode.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/env.h"
#include "experiments/csv_text.h"

namespace guidedrl {

std::string Timeseries::to_csv(const std::vector<std::string>& columns) const {
  std::vector<size_t> picked;
  const std::vector<std::string>& header = columns.empty() ? names : columns;
  for (const auto& column : header) {
    picked.push_back(signal_index(names, column, "time series"));
  }
  std::string out = csv_line(header);
  for (const auto& row : rows) {
    for (size_t i = 0; i < picked.size(); ++i) {
      out += fmt::format(i ? ",{:.17g}" : "{:.17g}", row.at(picked[i]));
    }
    out += '\n';
  }
  return out;
}

std::vector<std::string> with_env_signals(std::vector<std::string> columns, const Env& env) {
  const std::vector<std::string>& shared = required_signals();
  for (const std::string& name : env.signal_names()) {
    if (std::find(shared.begin(), shared.end(), name) == shared.end()) columns.push_back(name);
  }
  return columns;
}

ActionFunction zero_action() {
  return [](const std::vector<float>&, float* action) { action[0] = 0.0f; };
}

EpisodeResult run_episode(Env& env, uint64_t seed, const ActionFunction& act,
                          Timeseries* timeseries) {
  std::vector<float> action(env.action_dim(), 0.0f);
  std::vector<float> observation = env.reset(seed);
  ResponseAccumulator response(env.signal_names(), env.episode_info());
  if (timeseries) {
    timeseries->names = env.signal_names();
    timeseries->rows.clear();
    timeseries->rows.reserve(env.max_episode_steps());
  }
  EpisodeResult result;
  result.episode_info = env.episode_info();
  for (int k = 0; k < env.max_episode_steps(); ++k) {
    act(observation, action.data());
    const Step& step = env.step(action.data());
    response.add(step.info.signals);
    if (timeseries) timeseries->rows.push_back(step.info.signals);
    result.total_cost += step.info.cost;
    if (step.terminated) {
      result.terminated = true;
      result.termination_reason = step.info.termination_reason;
      break;
    }
    if (step.truncated) break;
    observation = step.observation;
  }
  result.response = response.finish();
  return result;
}

}  // namespace guidedrl
