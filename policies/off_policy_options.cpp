#include "policies/off_policy_options.h"

#include <fmt/format.h>

namespace guidedrl {

OffPolicyOptions OffPolicyOptions::from_config(ConfigReader& block,
                                               const OffPolicyOptions& defaults, int action_dim) {
  OffPolicyOptions o;
  o.action_scale = block.number("action_scale", defaults.action_scale, Range::positive());
  o.gamma = block.number("gamma", defaults.gamma, Range::closed(0.0, 1.0));
  o.tau = block.number("tau", defaults.tau, Range::closed(0.0, 1.0));
  o.batch_size = block.integer("batch_size", defaults.batch_size, Range::at_least(1));
  o.replay_capacity =
      block.integer("replay_capacity", defaults.replay_capacity, Range::at_least(1));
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
  ConfigReader actor = block.child("actor");
  o.actor = SquashedGaussianOptions::from_config(actor, defaults.actor);
  actor.done();
  ConfigReader critic = block.child("critic");
  o.critic = MlpOptions::from_config(critic, defaults.critic);
  critic.done();
  o.entropy_weight = block.number("entropy_weight", defaults.entropy_weight, Range::non_negative());
  o.learn_entropy_weight = block.boolean("learn_entropy_weight", defaults.learn_entropy_weight);
  o.target_entropy = block.number("target_entropy", -static_cast<double>(action_dim));
  o.cost_scale = block.number("cost_scale", defaults.cost_scale, Range::positive());
  return o;
}

std::vector<std::string> OffPolicyOptions::unfused_keys() const {
  if (cost_scale != 1.0) return {"cost_scale"};
  return {};
}

}  // namespace guidedrl
