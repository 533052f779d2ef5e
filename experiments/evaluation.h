#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/agent.h"
#include "experiments/env_setup.h"
#include "experiments/episode.h"
#include "experiments/run_options.h"

namespace guidedrl {

// The blocks an evaluation env is built from: the run's env and prior, and the LQR baseline.
struct EvaluationBlocks {
  Json env;
  Json prior;
  std::optional<Json> lqr_baseline;  // a prior block at α = 1
  std::shared_ptr<const ConfigOrigin> origin;
  std::string lqr_baseline_path;  // where it was set, for messages
};

// Evaluates a policy on one record, deterministically, next to its baselines: uncontrolled, the
// run's prior alone (when it has one), and the LQR at α = 1 (when configured). Envs are built
// once, so periodic evaluation costs only the episodes.
class RecordEvaluator {
 public:
  RecordEvaluator(const EvalRecord& record, const EvaluationBlocks& blocks);

  const std::string& name() const { return record_.name; }
  // The total cost of a deterministic episode of the agent's policy.
  double cost(Agent& agent, uint64_t seed);
  // Policy and baselines; writes timeseries*.csv and metrics.json into `directory` (created)
  // and returns the metrics.
  Json evaluate(Agent& agent, uint64_t seed, const std::string& directory);

 private:
  EvalRecord record_;
  ControlledEnv policy_env_;
  ControlledEnv uncontrolled_env_;
  std::optional<ControlledEnv> prior_env_;
  std::optional<ControlledEnv> lqr_env_;
};

// The deterministic policy of an agent as an episode action function.
ActionFunction deterministic_policy(Agent& agent);

}  // namespace guidedrl
