// TD3 on autograd, after Fujimoto et al. (2018), Algorithm 1, and CleanRL's td3_continuous_action.
#include "algorithms/td3/td3_agent.h"

#include <algorithm>

#include "algorithms/common/agent_backend.h"
#include "core/registry.h"
#include "policies/networks/actor_export.h"
#include "policies/optim/polyak.h"
#include "policies/optim/torch_adam.h"

namespace guidedrl {

namespace {

// What the critic optimiser trains: both Q networks, or Q1 alone (Q2 then stays as drawn).
std::vector<torch::Tensor> trained_critic_parameters(TwinQCritic& critic, bool twin) {
  return twin ? critic->parameters() : critic->q1()->parameters();
}

}  // namespace

Td3Options Td3Options::ddpg_defaults() {
  Td3Options d;
  d.twin_critics = false;
  d.policy_delay = 1;
  d.target_noise = 0.0;
  return d;
}

Td3Options Td3Options::from_config(ConfigReader& block, const AgentSpec& spec,
                                   const Td3Options& defaults) {
  Td3Options o;
  o.common = OffPolicyOptions::from_config(block, defaults.common, spec);
  ConfigReader actor = block.child("actor");
  o.actor = MlpOptions::from_config(actor, defaults.actor);
  actor.done();
  o.exploration_noise =
      block.number("exploration_noise", defaults.exploration_noise, Range::closed(0.0, 10.0));
  o.target_noise = block.number("target_noise", defaults.target_noise, Range::closed(0.0, 10.0));
  o.target_noise_clip =
      block.number("target_noise_clip", defaults.target_noise_clip, Range::closed(0.0, 10.0));
  o.policy_delay = static_cast<int>(
      block.integer("policy_delay", defaults.policy_delay, Range::closed(1, 1000)));
  o.twin_critics = block.boolean("twin_critics", defaults.twin_critics);
  return o;
}

Td3Agent::Td3Agent(const AgentSpec& spec, const Td3Options& options, const std::string& algorithm)
    : OffPolicyAgent(spec, options.common, algorithm),
      td3_(options),
      actor_(spec.observation_dim, options.actor, spec.action_dim),
      target_actor_(spec.observation_dim, options.actor, spec.action_dim),
      critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      target_critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      actor_optimizer_(actor_->parameters(), torch::optim::AdamOptions(options.common.lr_actor)),
      critic_optimizer_(trained_critic_parameters(critic_, options.twin_critics),
                        torch::optim::AdamOptions(options.common.lr_critic)) {
  torch::Generator actor_init = agent_generator(spec.seed, "actor_init");
  actor_->initialize(options.common.init, actor_init);
  torch::Generator critic_init = agent_generator(spec.seed, "critic_init");
  critic_->q1()->initialize(options.common.init, critic_init);
  critic_->q2()->initialize(options.common.init, critic_init);
  start_target_network(*target_actor_, *actor_);
  start_target_network(*target_critic_, *critic_);
  checkpoint_part("actor", *actor_);
  checkpoint_part("actor_optimizer", actor_optimizer_);
  checkpoint_algorithm_part("target_actor", *target_actor_);
  checkpoint_algorithm_part("critic", *critic_);
  checkpoint_algorithm_part("target_critic", *target_critic_);
  checkpoint_algorithm_part("critic_optimizer", critic_optimizer_);
  checkpoint_algorithm_part("updates", updates_);
}

torch::Tensor Td3Agent::deterministic_action(Mlp& network, const torch::Tensor& observation) {
  return torch::tanh(network->forward(observation));
}

void Td3Agent::act(const float* observation, bool deterministic, float* action) {
  torch::NoGradGuard no_grad;
  const torch::Tensor s = torch::from_blob(const_cast<float*>(network_observation(observation)),
                                           {1, spec_.observation_dim});
  torch::Tensor a = deterministic_action(actor_, s)[0];
  if (!deterministic && td3_.exploration_noise > 0) {
    a = (a + td3_.exploration_noise * torch::randn(a.sizes(), exploration_generator_))
            .clamp(-1.0, 1.0);
  }
  const float* out = a.data_ptr<float>();
  for (int j = 0; j < spec_.action_dim; ++j) {
    action[j] = static_cast<float>(options_.action_scale * out[j]);
  }
}

torch::Tensor Td3Agent::critic_target(const ReplayBatch& b, const torch::Tensor& noise) {
  torch::NoGradGuard no_grad;
  // Target policy smoothing: ā' = clip(μ̄(s') + clip(σ̃ ε, -c, c), -1, 1).
  const torch::Tensor smoothing =
      (td3_.target_noise * noise).clamp(-td3_.target_noise_clip, td3_.target_noise_clip);
  const torch::Tensor next_action =
      (deterministic_action(target_actor_, b.next_observation) + smoothing).clamp(-1.0, 1.0);
  // Clipped double Q on the target critics; r̃ = cost_scale · r.
  const auto [q1, q2] = target_critic_->forward(b.next_observation, next_action);
  const torch::Tensor next_q = td3_.twin_critics ? torch::min(q1, q2) : q1;
  return options_.cost_scale * b.reward + options_.gamma * (1.0 - b.done) * next_q;
}

Td3Agent::CriticLoss Td3Agent::critic_loss(const ReplayBatch& b, const torch::Tensor& target) {
  const auto [q1, q2] = critic_->forward(b.observation, b.action);
  const torch::Tensor loss = (q1 - target).square().mean();
  return {td3_.twin_critics ? loss + (q2 - target).square().mean() : loss, q1};
}

torch::Tensor Td3Agent::actor_loss(const ReplayBatch& b) {
  // Q1 alone drives the actor (Fujimoto et al., §4.2), through the critic just stepped.
  return -critic_->q1()
              ->forward(torch::cat({b.observation, deterministic_action(actor_, b.observation)}, 1))
              .squeeze(-1)
              .mean();
}

UpdateStats Td3Agent::update() {
  const double decay = learning_rate_factor();
  set_learning_rate(actor_optimizer_, options_.lr_actor * decay);
  set_learning_rate(critic_optimizer_, options_.lr_critic * decay);
  const ReplayBatch& b = sample_batch();
  torch::Tensor noise = torch::empty({options_.batch_size, spec_.action_dim});
  draw_noise(noise);

  // 1. Target y = r̃ + γ (1 - d) min_j Q̄_j(s', ā').
  const torch::Tensor y = critic_target(b, noise);
  // 2. Critic loss Σ_j mean((Q_j(s, a) - y)²); one optimiser for both.
  const CriticLoss critic = critic_loss(b, y);
  minimise_step(critic_optimizer_, critic.loss);
  UpdateStats stats = {{"critic_loss", critic.loss.item<double>()},
                       {"q", critic.q1.mean().item<double>()}};

  // 3. Every policy_delay-th update: the actor on -mean Q1(s, μ(s)), then Polyak on both targets.
  ++updates_.value;
  if (updates_.value % td3_.policy_delay == 0) {
    const torch::Tensor actor = actor_loss(b);
    minimise_step(actor_optimizer_, actor);
    stats["actor_loss"] = actor.item<double>();
    polyak_update(*target_actor_, *actor_, options_.tau);
    polyak_update(*target_critic_, *critic_, options_.tau);
  }
  return stats;
}

void Td3Agent::export_policy(const std::string& path) const {
  export_tanh_policy(*actor_, spec_.action_dim, options_.action_scale, path,
                     export_standardization());
}

namespace {

template <Td3Options (*defaults)()>
std::unique_ptr<Agent> create(ConfigReader& block, const AgentSpec& spec, const char* name) {
  const Td3Options options = Td3Options::from_config(block, spec, defaults());
  read_autograd_backend(block);
  return std::make_unique<Td3Agent>(spec, options, name);
}

}  // namespace

GUIDEDRL_REGISTER(AgentRegistry, "td3", [](ConfigReader& block, const AgentSpec& spec) {
  return create<&Td3Options::td3_defaults>(block, spec, "td3");
});
GUIDEDRL_REGISTER(AgentRegistry, "ddpg", [](ConfigReader& block, const AgentSpec& spec) {
  return create<&Td3Options::ddpg_defaults>(block, spec, "ddpg");
});

}  // namespace guidedrl
