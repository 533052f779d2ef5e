#include "algorithms/sac/sac_base.h"

#include "policies/optim/polyak.h"

namespace guidedrl {

SacOptions SacOptions::from_config(ConfigReader& block, const AgentSpec& spec) {
  SacOptions o;
  o.common = MaxEntropyOptions::from_config(block, MaxEntropyOptions{}, spec);
  o.twin_critics = block.boolean("twin_critics", o.twin_critics);
  return o;
}

std::vector<std::string> SacOptions::unfused_keys() const {
  std::vector<std::string> keys = common.unfused_keys();
  if (!twin_critics) keys.push_back("twin_critics");
  return keys;
}

SacBase::SacBase(const AgentSpec& spec, const SacOptions& options)
    : MaxEntropyAgent(spec, options.common, "sac"),
      sac_(options),
      critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      target_critic_(spec.observation_dim, spec.action_dim, options.common.critic) {
  torch::Generator init = agent_generator(spec.seed, "critic_init");
  critic_->q1()->initialize(options.common.init, init);
  critic_->q2()->initialize(options.common.init, init);
  start_target_network(*target_critic_, *critic_);
  checkpoint_algorithm_part("critic", *critic_);
  checkpoint_algorithm_part("target_critic", *target_critic_);
}

}  // namespace guidedrl
