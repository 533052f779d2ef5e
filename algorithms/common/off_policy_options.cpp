#include "algorithms/common/off_policy_options.h"

#include <fmt/format.h>

namespace guidedrl {

namespace {

// A batch beyond 65536 transitions is no minibatch, and its passes' activations grow with it.
constexpr double kMaxBatchSize = 65536;
constexpr double kMaxReplayCapacity = 1e8;
// The replay buffer reserves its whole capacity when the agent is built: 16 GiB is more than a
// workstation gives one run.
constexpr double kMaxReplayBytes = 16.0 * (1 << 30);

// The bytes the replay buffer holds per transition: observation, action, next observation,
// reward, cost and done as floats, and its sampling order as a 64-bit index.
double replay_bytes_per_transition(const AgentSpec& spec) {
  return 4.0 * (2 * spec.observation_dim + spec.action_dim + 3) + 8.0;
}

}  // namespace

OffPolicyOptions OffPolicyOptions::from_config(ConfigReader& block,
                                               const OffPolicyOptions& defaults,
                                               const AgentSpec& spec) {
  OffPolicyOptions o;
  o.action_scale = block.number("action_scale", defaults.action_scale, Range::positive());
  o.gamma = block.number("gamma", defaults.gamma, Range::closed(0.0, 1.0));
  o.tau = block.number("tau", defaults.tau, Range::closed(0.0, 1.0));
  o.batch_size = block.integer("batch_size", defaults.batch_size, Range::closed(1, kMaxBatchSize));
  o.replay_capacity = block.integer("replay_capacity", defaults.replay_capacity,
                                    Range::closed(1, kMaxReplayCapacity));
  const double replay_bytes = o.replay_capacity * replay_bytes_per_transition(spec);
  if (replay_bytes > kMaxReplayBytes) {
    block.fail(
        "replay_capacity",
        fmt::format("{} transitions of {:g} bytes need {:.1f} GiB; expected at most {:g} GiB",
                    o.replay_capacity, replay_bytes_per_transition(spec), replay_bytes / (1 << 30),
                    kMaxReplayBytes / (1 << 30)));
  }
  if (o.replay_capacity < o.batch_size) {
    block.fail("replay_capacity", fmt::format("expected an integer >= {} = {}",
                                              block.key_path("batch_size"), o.batch_size));
  }
  o.replay_with_replacement =
      block.boolean("replay_with_replacement", defaults.replay_with_replacement);
  o.terminal_at_time_limit =
      block.boolean("terminal_at_time_limit", defaults.terminal_at_time_limit);
  o.lr_actor = block.number("lr_actor", defaults.lr_actor, Range::non_negative());
  o.lr_critic = block.number("lr_critic", defaults.lr_critic, Range::non_negative());
  o.lr_decay_steps =
      block.integer("lr_decay_steps", defaults.lr_decay_steps, Range::exact_non_negative());
  o.init = read_initialization(block, "init", defaults.init);
  ConfigReader critic = block.child("critic");
  o.critic = MlpOptions::from_config(critic, defaults.critic);
  critic.done();
  o.cost_scale = block.number("cost_scale", defaults.cost_scale, Range::positive());
  o.normalize_observations =
      block.string("observation_normalization", defaults.normalize_observations ? "running" : "none",
                   {"none", "running"}) == "running";
  o.n_step = static_cast<int>(block.integer("n_step", defaults.n_step, Range::closed(1, 1000)));
  return o;
}

MaxEntropyOptions MaxEntropyOptions::from_config(ConfigReader& block,
                                                 const MaxEntropyOptions& defaults,
                                                 const AgentSpec& spec) {
  MaxEntropyOptions o;
  static_cast<OffPolicyOptions&>(o) = OffPolicyOptions::from_config(block, defaults, spec);
  ConfigReader actor = block.child("actor");
  o.actor = SquashedGaussianOptions::from_config(actor, defaults.actor);
  actor.done();
  o.entropy_weight = block.number("entropy_weight", defaults.entropy_weight, Range::non_negative());
  o.learn_entropy_weight = block.boolean("learn_entropy_weight", defaults.learn_entropy_weight);
  o.target_entropy = block.number("target_entropy", -static_cast<double>(spec.action_dim));
  return o;
}

std::vector<std::string> OffPolicyOptions::unfused_keys() const {
  std::vector<std::string> keys;
  if (cost_scale != 1.0) keys.push_back("cost_scale");
  if (normalize_observations) keys.push_back("observation_normalization");
  if (n_step != 1) keys.push_back("n_step");
  return keys;
}

}  // namespace guidedrl
