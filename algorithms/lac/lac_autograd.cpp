// LAC on autograd, following the sequential update of algorithms.md step by step.
#include "algorithms/lac/lac_autograd.h"

#include "policies/optim/polyak.h"
#include "policies/optim/torch_adam.h"

namespace guidedrl {

LacAutogradAgent::LacAutogradAgent(const AgentSpec& spec, const LacOptions& options)
    : LacBase(spec, options),
      actor_optimizer_(actor_->parameters(), torch::optim::AdamOptions(options.common.lr_actor)),
      critic_optimizer_(critic_->parameters(),
                        torch::optim::AdamOptions(options.common.lr_critic)) {
  checkpoint_actor_optimizer(actor_optimizer_);
  checkpoint_algorithm_part("critic_optimizer", critic_optimizer_);
}

torch::Tensor LacAutogradAgent::scaled_cost(const ReplayBatch& batch) const {
  return options_.cost_scale * batch.cost;
}

torch::Tensor LacAutogradAgent::critic_target(const ReplayBatch& b, const torch::Tensor& noise) {
  torch::NoGradGuard no_grad;
  // a'' ~ π_θ'(s') from the target actor (target_action "actor": from the current one).
  SquashedGaussianActor& next_actor =
      lac_.target_action == TargetAction::kTargetActor ? target_actor_ : actor_;
  const torch::Tensor next_action = next_actor->sample(b.next_observation, noise).action;
  return scaled_cost(b) +
         options_.gamma * (1.0 - b.done) * target_critic_->forward(b.next_observation, next_action);
}

LacAutogradAgent::ActorLoss LacAutogradAgent::actor_loss(const ReplayBatch& b,
                                                         const torch::Tensor& noise) {
  const int64_t n = b.observation.size(0);
  // ã ~ π_θ(s) and ã' ~ π_θ(s'), reparameterised.
  const auto on_s = actor_->sample(b.observation, noise.narrow(0, 0, n));
  const auto on_next = actor_->sample(b.next_observation, noise.narrow(0, n, n));
  // Δ = mean(L_φ(s', ã') - sg(L_φ(s, a)) + α3 c̃): the critic is the one just stepped.
  const torch::Tensor delta =
      (critic_->forward(b.next_observation, on_next.action) -
       critic_->forward(b.observation, b.action).detach() + lac_.alpha3 * scaled_cost(b))
          .mean();
  // J_π = sg(λ) Δ + sg(β_H) mean(log π_θ(ã|s)), the entropy term only with actor_entropy.
  torch::Tensor loss = lambda_.value() * delta;
  if (lac_.actor_entropy) loss = loss + entropy_weight_.value() * on_s.log_prob.mean();
  return {loss, delta, on_s.log_prob};
}

UpdateStats LacAutogradAgent::update() {
  const OffPolicyOptions& o = options_;
  const double decay = learning_rate_decay();
  set_learning_rate(actor_optimizer_, o.lr_actor * decay);
  set_learning_rate(critic_optimizer_, o.lr_critic * decay);
  lambda_.set_learning_rate(o.lr_actor * decay);
  const ReplayBatch& b = sample_batch();
  // The noises in the order the fused update draws them: the target's, then the actor's.
  torch::Tensor target_noise = torch::empty({o.batch_size, spec_.action_dim});
  torch::Tensor actor_noise = torch::empty({2 * o.batch_size, spec_.action_dim});
  draw_noise(target_noise);
  draw_noise(actor_noise);

  // 1. Critic target y = c̃ + γ (1 - d) L_φ'(s', a''), where L = Σ_j h_j² (lyapunov_output).
  const torch::Tensor y = critic_target(b, target_noise);

  // 2. Critic loss J_L = mean((L_φ(s, a) - y)²); step the critic.
  const torch::Tensor lyapunov = critic_->forward(b.observation, b.action);
  const torch::Tensor critic_loss = (lyapunov - y).square().mean();
  minimise_step(critic_optimizer_, critic_loss);

  // 3. Actor loss J_π; step only the actor (the critic's gradients from it are cleared by the
  //    next critic step).
  const ActorLoss actor = actor_loss(b, actor_noise);
  minimise_step(actor_optimizer_, actor.loss);
  const double mean_log_prob = actor.log_prob.mean().item<double>();
  const double delta = actor.lyapunov_decrease.item<double>();

  UpdateStats stats = {{"critic_loss", critic_loss.item<double>()},
                       {"actor_loss", actor.loss.item<double>()},
                       {"lyapunov", lyapunov.mean().item<double>()},
                       {"lyapunov_decrease", delta},
                       {"entropy", -mean_log_prob}};
  // 4. Entropy weight: J_β = -mean(log β_H · sg(log π + H̄)).
  if (lac_.actor_entropy) {
    stats["entropy_weight_loss"] = update_entropy_weight(mean_log_prob);
    stats["entropy_weight"] = entropy_weight_.value();
  }
  // 5. Multiplier: J_λ = -log λ · sg(Δ).
  if (lac_.learn_lambda) stats["lambda_loss"] = lambda_.update(delta);
  stats["lambda"] = lambda_.value();

  // 6. Polyak averages of the targets.
  polyak_update(*target_critic_, *critic_, o.tau);
  polyak_update(*target_actor_, *actor_, o.tau);
  return stats;
}

}  // namespace guidedrl
