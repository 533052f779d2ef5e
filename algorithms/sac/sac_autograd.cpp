// SAC v2 on autograd, following algorithms.md step by step.
#include "algorithms/sac/sac_autograd.h"

#include "policies/optim/polyak.h"
#include "policies/optim/torch_adam.h"

namespace guidedrl {

namespace {

// What the critic optimiser trains: both Q networks, or Q1 alone (Q2 then stays as drawn).
std::vector<torch::Tensor> trained_critic_parameters(TwinQCritic& critic, bool twin) {
  return twin ? critic->parameters() : critic->q1()->parameters();
}

}  // namespace

SacAutogradAgent::SacAutogradAgent(const AgentSpec& spec, const SacOptions& options)
    : SacBase(spec, options),
      actor_optimizer_(actor_->parameters(), torch::optim::AdamOptions(options.common.lr_actor)),
      critic_optimizer_(trained_critic_parameters(critic_, options.twin_critics),
                        torch::optim::AdamOptions(options.common.lr_critic)) {
  checkpoint_actor_optimizer(actor_optimizer_);
  checkpoint_algorithm_part("critic_optimizer", critic_optimizer_);
}

torch::Tensor SacAutogradAgent::q_value(TwinQCritic& critic, const torch::Tensor& observation,
                                        const torch::Tensor& action) const {
  const auto [q1, q2] = critic->forward(observation, action);
  return sac_.twin_critics ? torch::min(q1, q2) : q1;
}

torch::Tensor SacAutogradAgent::critic_target(const ReplayBatch& b, const torch::Tensor& noise) {
  torch::NoGradGuard no_grad;
  // a' ~ π_θ(s') from the current actor; r̃ = cost_scale · r.
  const auto next = actor_->sample(b.next_observation, noise);
  const double beta = entropy_weight_.value();
  return options_.cost_scale * b.reward +
         options_.gamma * (1.0 - b.done) *
             (q_value(target_critic_, b.next_observation, next.action) - beta * next.log_prob);
}

torch::Tensor SacAutogradAgent::critic_loss(const ReplayBatch& b, const torch::Tensor& target) {
  const auto [q1, q2] = critic_->forward(b.observation, b.action);
  const torch::Tensor loss = (q1 - target).square().mean();
  return sac_.twin_critics ? loss + (q2 - target).square().mean() : loss;
}

SacAutogradAgent::ActorLoss SacAutogradAgent::actor_loss(const ReplayBatch& b,
                                                         const torch::Tensor& noise) {
  // ã ~ π_θ(s), reparameterised, through the critics just stepped.
  const auto sample = actor_->sample(b.observation, noise);
  const torch::Tensor q = q_value(critic_, b.observation, sample.action);
  const double beta = entropy_weight_.value();
  return {(beta * sample.log_prob - q).mean(), q, sample.log_prob};
}

UpdateStats SacAutogradAgent::update() {
  const OffPolicyOptions& o = options_;
  const double decay = learning_rate_decay();
  set_learning_rate(actor_optimizer_, o.lr_actor * decay);
  set_learning_rate(critic_optimizer_, o.lr_critic * decay);
  const ReplayBatch& b = sample_batch();
  // The noises in the order the fused update draws them: the target's, then the actor's.
  torch::Tensor target_noise = torch::empty({o.batch_size, spec_.action_dim});
  torch::Tensor actor_noise = torch::empty({o.batch_size, spec_.action_dim});
  draw_noise(target_noise);
  draw_noise(actor_noise);

  // 1. Target y = r̃ + γ (1 - d) (min_j Q̄_j(s', a') - β_H log π(a'|s')).
  const torch::Tensor y = critic_target(b, target_noise);

  // 2. Critic loss Σ_j mean((Q_j(s, a) - y)²); one optimiser for both.
  const torch::Tensor critic = critic_loss(b, y);
  minimise_step(critic_optimizer_, critic);

  // 3. Actor loss mean(sg(β_H) log π(ã|s) - min_j Q_j(s, ã)); step only the actor (the critics'
  //    gradients from it are cleared by the next critic step).
  const ActorLoss actor = actor_loss(b, actor_noise);
  minimise_step(actor_optimizer_, actor.loss);
  const double mean_log_prob = actor.log_prob.mean().item<double>();

  // 4. Entropy weight: J_β = -mean(log β_H · sg(log π + H̄)).
  const double entropy_weight_loss = update_entropy_weight(mean_log_prob);
  // 5. Polyak on the critics.
  polyak_update(*target_critic_, *critic_, o.tau);

  return {
      {"critic_loss", critic.item<double>()},      {"actor_loss", actor.loss.item<double>()},
      {"q", actor.q.mean().item<double>()},        {"entropy", -mean_log_prob},
      {"entropy_weight", entropy_weight_.value()}, {"entropy_weight_loss", entropy_weight_loss}};
}

}  // namespace guidedrl
