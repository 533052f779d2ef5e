#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/registry.h"

namespace guidedrl {

// What an agent is built for.
struct AgentSpec {
  int observation_dim = 0;
  int action_dim = 0;
  uint64_t seed = 0;
};

// One environment transition, viewed (not owned). Arrays have the spec's dimensions.
struct Transition {
  const float* observation = nullptr;
  const float* action = nullptr;  // as returned by act() (or the supervisor's replacement)
  double reward = 0.0;
  double cost = 0.0;  // = -reward for the envs shipped here; LAC learns from it
  const float* next_observation = nullptr;
  bool terminated = false;  // stored as "done": no bootstrap from next_observation
  bool truncated = false;
  bool own_action = true;  // false when a supervisor replaced the agent's action
};

// Named scalars reported by one update (losses, multipliers, entropy, ...). An update may leave
// out a stat it declares (a delayed actor step, say): progress.csv averages each over the updates
// that reported it.
using UpdateStats = std::map<std::string, double>;

// The trainer's update settings (train.learning_starts, train.updates_per_step), which an agent
// may follow or not when it says how many updates it wants.
struct UpdateSchedule {
  int64_t learning_starts = 0;
  int updates_per_step = 1;
};

// A learning controller. act() maps an observation to the env's action: the RL part of the
// control, in [-action_scale, action_scale]^action_dim (the agent's own `action_scale`).
class Agent {
 public:
  virtual ~Agent() = default;

  virtual void act(const float* observation, bool deterministic, float* action) = 0;
  virtual void observe(const Transition& transition) = 0;
  // Transitions stored so far (the trainer's learning_starts counts these).
  virtual int64_t stored_transitions() const = 0;
  // How many update() calls the agent wants now; the trainer asks after every env step. An
  // off-policy learner follows the schedule (the default); an on-policy one answers 0 until its
  // rollout is full, then the number of minibatch steps it takes on it.
  virtual int updates_due(const UpdateSchedule& schedule) const {
    return stored_transitions() > schedule.learning_starts ? schedule.updates_per_step : 0;
  }
  // One gradient update (a replay batch, or one minibatch of a rollout).
  virtual UpdateStats update() = 0;
  // The fewest stored transitions update() works with (e.g. a batch drawn without replacement).
  virtual int64_t minimum_transitions() const { return 1; }
  // The stats progress.csv reports, in its column order, each averaged over an episode's updates
  // (an empty cell where the updates did not report it). Fixed before training starts.
  virtual std::vector<std::string> stat_names() const { return {}; }
  // Which implementation of the update trains it ("fused" for a hand-written one), for
  // summary.json's agent_backend and log.txt.
  virtual std::string backend() const { return "autograd"; }
  // Floating-point operations of one update(), where the agent counts them (for benchmarks).
  virtual std::optional<double> update_flops() const { return std::nullopt; }

  // Everything needed to continue training identically: networks, targets, optimisers,
  // scalars, replay buffer and random states.
  virtual void save(const std::string& directory) const = 0;
  virtual void load(const std::string& directory) = 0;
  // The deterministic actor as a TorchScript file: observation [B, obs_dim] -> action [B, dim].
  virtual void export_policy(const std::string& path) const = 0;
};

using AgentRegistry = Registry<Agent, const AgentSpec&>;

inline std::unique_ptr<Agent> make_agent(ConfigReader& block, const AgentSpec& spec) {
  return AgentRegistry::instance().build(block, spec);
}

}  // namespace guidedrl
