#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/prior.h"
#include "core/registry.h"

namespace guidedrl {

// Everything step() reports besides the observation (Gymnasium's info dict, flattened).
struct StepInfo {
  double cost = 0.0;               // >= 0; reward = -cost
  std::string termination_reason;  // non-empty when terminated, e.g. the divergence guard
  // Per-step signals (displacement, forces, ...) aligned with Env::signal_names().
  std::vector<double> signals;
};

// The plant linearised about rest in the prior's state coordinates: x' = A x + B u, with u held
// over each control period. Lets tools judge a linear prior's true closed loop.
struct LinearModel {
  int state_dim = 0, force_dim = 0;
  std::vector<double> A;  // state_dim x state_dim, row-major
  std::vector<double> B;  // state_dim x force_dim, row-major
  double control_period = 0.0;
};

struct Step {
  std::vector<float> observation;
  double reward = 0.0;
  bool terminated = false;  // the MDP ended (e.g. divergence): no bootstrap
  bool truncated = false;   // the time limit ended the episode
  StepInfo info;
};

// A control task with Gymnasium semantics. The action is the RL part of the control in physical
// units (e.g. newtons); the env adds its prior's action, if it has one, and applies its limits.
// step() and reset() return references to buffers owned by the env (valid until the next call),
// so that no memory is allocated per step.
class Env {
 public:
  virtual ~Env() = default;

  // Starts an episode. The seed selects the episode's randomness (e.g. which ground motion);
  // without one the env continues its own sequence.
  virtual const std::vector<float>& reset(std::optional<uint64_t> seed = std::nullopt) = 0;
  virtual const Step& step(const float* action) = 0;

  virtual int observation_dim() const = 0;
  virtual int action_dim() const = 0;
  virtual int max_episode_steps() const = 0;
  // Names of StepInfo::signals, fixed for the env's lifetime.
  virtual const std::vector<std::string>& signal_names() const = 0;
  // Signals at reset (same layout as StepInfo::signals).
  virtual const std::vector<double>& reset_signals() const = 0;
  // A short description of the current episode (e.g. the ground-motion record's name).
  virtual std::string episode_label() const { return ""; }
  // Facts about the current episode worth reporting (record length, PGA, ...).
  virtual Json episode_info() const { return Json::object(); }
  // The prior that guides this env's actions, or nullptr.
  virtual const Prior* prior() const { return nullptr; }
  // The measured state the prior and the safety shield act on, [q; q'] (floor displacements and
  // velocities relative to the ground), after the last reset() or step().
  virtual const std::vector<double>& state() const = 0;
  // What a prior for this env is designed with (PriorContext: sizes, period, force placement).
  virtual PriorContext prior_context() const = 0;
  // The linearised plant, when the env has one.
  virtual std::optional<LinearModel> linearization() const { return std::nullopt; }
};

// The signals guidedrl's commands read by name (response metrics, time series, the training log),
// which every env reports among its signal_names(): time [s], x, v [m, m/s], abs_acc, ground_acc
// [m/s²], and force, force_rl, force_prior [N] (the force applied and its RL and prior parts).
const std::vector<std::string>& required_signals();

// The position of `name` in `names`; an InputError that starts with `where` otherwise.
int signal_index(const std::vector<std::string>& names, const std::string& name,
                 const std::string& where);

// The positions of "base.1", "base.2", ... in `names`, up to the first that is missing (a
// building's per-floor or per-actuator signals; empty for an env without them).
std::vector<int> numbered_signals(const std::vector<std::string>& names, const std::string& base);

// Reads a control period (env.dt): > 0 and at most 1000 s, as a period beyond it controls no
// structure and the work of a control step grows with its length.
double read_control_period(ConfigReader& block, std::optional<double> fallback);

// Builds an env's prior once the env has read its own block: the env knows its forces and
// state, which the prior's design needs (PriorContext).
using PriorFactory = std::function<std::shared_ptr<const Prior>(const PriorContext&)>;

using EnvRegistry = Registry<Env, const PriorFactory&>;

inline std::unique_ptr<Env> make_env(ConfigReader& block, const PriorFactory& prior) {
  return EnvRegistry::instance().build(block, prior);
}

// An env guided by a prior built beforehand (whatever the env's PriorContext).
inline std::unique_ptr<Env> make_env(ConfigReader& block, std::shared_ptr<const Prior> prior) {
  return make_env(block, [&prior](const PriorContext&) { return prior; });
}

}  // namespace guidedrl
