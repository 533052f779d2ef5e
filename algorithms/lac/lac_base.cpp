#include "algorithms/lac/lac_base.h"

#include "policies/optim/polyak.h"

namespace guidedrl {

MaxEntropyOptions LacOptions::defaults() {
  MaxEntropyOptions d;
  d.action_scale = 1.0;
  d.gamma = 0.999;  // paper table: 0.998
  d.tau = 5e-3;
  d.batch_size = 256;
  d.replay_capacity = 1'000'000;
  d.replay_with_replacement = false;
  d.terminal_at_time_limit = true;
  d.lr_actor = 1e-4;
  d.lr_critic = 3e-4;
  d.lr_decay_steps = 10'000'000;
  d.init = Initialization::kTorchDefault;
  d.actor.network = {{256, 256, 256}, Activation::kLeakyRelu};
  d.actor.log_std_min = -10.0;
  d.actor.log_std_max = 1.0;
  d.critic = {{256, 256, 256}, Activation::kLeakyRelu};
  d.entropy_weight = 2.0;
  d.learn_entropy_weight = true;
  return d;
}

LacOptions LacOptions::from_config(ConfigReader& block, const AgentSpec& spec) {
  LacOptions o;
  o.common = MaxEntropyOptions::from_config(block, defaults(), spec);
  o.alpha3 = block.number("alpha3", o.alpha3, Range::non_negative());
  o.lambda = block.number("lambda", o.lambda, Range::closed(0.0, 1.0));
  const std::string output =
      block.string("lyapunov_output", "sum_of_squares", {"sum_of_squares", "scalar", "softplus"});
  o.lyapunov_output = output == "scalar"     ? LyapunovOutput::kScalar
                      : output == "softplus" ? LyapunovOutput::kSoftplus
                                             : LyapunovOutput::kSumOfSquares;
  o.actor_entropy = block.boolean("actor_entropy", o.actor_entropy);
  o.learn_lambda = block.boolean("learn_lambda", o.learn_lambda);
  o.target_action =
      block.string("target_action", "target_actor", {"target_actor", "actor"}) == "actor"
          ? TargetAction::kActor
          : TargetAction::kTargetActor;
  return o;
}

std::vector<std::string> LacOptions::unfused_keys() const {
  std::vector<std::string> keys = common.unfused_keys();
  if (lyapunov_output != LyapunovOutput::kSumOfSquares) keys.push_back("lyapunov_output");
  if (!actor_entropy) keys.push_back("actor_entropy");
  if (!learn_lambda) keys.push_back("learn_lambda");
  if (target_action != TargetAction::kTargetActor) keys.push_back("target_action");
  return keys;
}

LacBase::LacBase(const AgentSpec& spec, const LacOptions& options)
    : MaxEntropyAgent(spec, options.common, "lac"),
      lac_(options),
      critic_(spec.observation_dim, spec.action_dim, options.common.critic,
              options.lyapunov_output),
      target_critic_(spec.observation_dim, spec.action_dim, options.common.critic,
                     options.lyapunov_output),
      target_actor_(spec.observation_dim, spec.action_dim, options.common.actor),
      lambda_(options.lambda, options.common.lr_actor, 1.0) {
  torch::Generator init = agent_generator(spec.seed, "critic_init");
  critic_->network()->initialize(options.common.init, init);
  start_target_network(*target_critic_, *critic_);
  start_target_network(*target_actor_, *actor_);
  checkpoint_algorithm_part("critic", *critic_);
  checkpoint_algorithm_part("target_critic", *target_critic_);
  checkpoint_algorithm_part("target_actor", *target_actor_);
  checkpoint_algorithm_part("lambda", lambda_);
}

}  // namespace guidedrl
