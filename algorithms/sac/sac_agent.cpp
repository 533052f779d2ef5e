// SAC v2, following algorithms.md step by step.
#include "algorithms/sac/sac_agent.h"

#include "policies/checkpoint_parts.h"
#include "policies/frozen_parameters.h"
#include "policies/polyak.h"

namespace guidedrl {

SacOptions SacOptions::from_config(ConfigReader& block, int action_dim) {
  SacOptions o;
  o.common = OffPolicyOptions::from_config(block, OffPolicyOptions{}, action_dim);
  return o;
}

torch::Tensor soft_q_target(const torch::Tensor& reward, const torch::Tensor& done,
                            const torch::Tensor& next_q1, const torch::Tensor& next_q2,
                            const torch::Tensor& next_log_prob, double entropy_weight,
                            double gamma) {
  return reward +
         gamma * (1.0 - done) * (torch::min(next_q1, next_q2) - entropy_weight * next_log_prob);
}

SacAgent::SacAgent(const AgentSpec& spec, const SacOptions& options)
    : OffPolicyAgent(spec, options.common),
      critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      target_critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      critic_optimizer_(*critic_, options.common.lr_critic),
      target_critic_parameters_(*target_critic_),
      target_noise_(torch::empty({options.common.batch_size, spec.action_dim})),
      actor_noise_(torch::empty({options.common.batch_size, spec.action_dim})) {
  torch::Generator init = agent_generator(spec.seed, "critic_init");
  critic_->q1()->initialize(options.common.init, init);
  critic_->q2()->initialize(options.common.init, init);
  start_target_network(*target_critic_, *critic_);
}

std::unique_ptr<Agent> SacAgent::create(ConfigReader& block, const AgentSpec& spec) {
  return std::make_unique<SacAgent>(spec, SacOptions::from_config(block, spec.action_dim));
}

UpdateStats SacAgent::update() {
  const OffPolicyOptions& o = options_;
  apply_learning_rate_decay(critic_optimizer_);
  const ReplayBatch& b = sample_batch();
  const double beta = entropy_weight_.value();

  // 1. Target (no grad): a' ~ π_θ(s'), y = r + γ (1 - d) (min_j Q̄_j(s', a') - β_H log π(a'|s')).
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    draw_noise(target_noise_);
    const auto next = actor_->sample(b.next_observation, target_noise_);
    auto [q1, q2] = target_critic_->forward(b.next_observation, next.action);
    target = soft_q_target(b.reward, b.done, q1, q2, next.log_prob, beta, o.gamma);
  }

  // 2. Critic loss Σ_j mean((Q_j(s, a) - y)²); one optimiser for both.
  auto [q1, q2] = critic_->forward(b.observation, b.action);
  const torch::Tensor critic_loss = (q1 - target).square().mean() + (q2 - target).square().mean();
  critic_optimizer_.zero_grad();
  critic_loss.backward();
  critic_optimizer_.step();

  // 3. Actor loss mean(sg(β_H) log π(ã|s) - min_j Q_j(s, ã)), ã reparameterised; critics frozen.
  draw_noise(actor_noise_);
  const auto sample = actor_->sample(b.observation, actor_noise_);
  torch::Tensor actor_loss, q;
  {
    FrozenParameters frozen(*critic_);
    q = critic_->min_q(b.observation, sample.action);
    actor_loss = (beta * sample.log_prob - q).mean();
    actor_optimizer_.zero_grad();
    actor_loss.backward();
    actor_optimizer_.step();
  }

  // 4. Entropy weight: J_β = -mean(log β_H · sg(log π + H̄)).
  const double mean_log_prob = sample.log_prob.mean().item<double>();
  const double entropy_weight_loss = update_entropy_weight(mean_log_prob);
  // 5. Polyak on the critics.
  polyak_update(target_critic_parameters_, critic_optimizer_.parameters(), o.tau);

  return {{"critic_loss", critic_loss.item<double>()},
          {"actor_loss", actor_loss.item<double>()},
          {"q", q.mean().item<double>()},
          {"entropy", -mean_log_prob},
          {"entropy_weight", entropy_weight_.value()},
          {"entropy_weight_loss", entropy_weight_loss}};
}

double SacAgent::update_flops() const {
  // Counted as LacAgent::update_flops: ×1 forward only, ×3 with weight gradients, ×2 through the
  // frozen critics.
  const double actor = 2.0 * actor_->network()->multiply_adds();
  const double critics = 2.0 * (critic_->q1()->multiply_adds() + critic_->q2()->multiply_adds());
  const double n = static_cast<double>(options_.batch_size);
  return n * (actor + critics)                   // 1. actor and target critics on s'
         + 3.0 * n * critics                     // 2. critic step
         + 3.0 * n * actor + 2.0 * n * critics;  // 3. actor step
}

void SacAgent::save_state(torch::serialize::OutputArchive& archive) const {
  write_part(archive, "critic", *critic_);
  write_part(archive, "target_critic", *target_critic_);
  write_part(archive, "critic_optimizer", critic_optimizer_);
}

void SacAgent::load_state(torch::serialize::InputArchive& archive) {
  read_part(archive, "critic", *critic_);
  read_part(archive, "target_critic", *target_critic_);
  read_part(archive, "critic_optimizer", critic_optimizer_);
}

GUIDEDRL_REGISTER(AgentRegistry, "sac", &SacAgent::create);

}  // namespace guidedrl
