// LAC, following the sequential update of algorithms.md step by step.
#include "algorithms/lac/lac_agent.h"

#include "policies/checkpoint_parts.h"
#include "policies/frozen_parameters.h"
#include "policies/polyak.h"

namespace guidedrl {

OffPolicyOptions LacOptions::defaults() {
  OffPolicyOptions d;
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

LacOptions LacOptions::from_config(ConfigReader& block, int action_dim) {
  LacOptions o;
  o.common = OffPolicyOptions::from_config(block, defaults(), action_dim);
  o.alpha3 = block.number("alpha3", o.alpha3, Range::non_negative());
  o.lambda = block.number("lambda", o.lambda, Range::closed(0.0, 1.0));
  return o;
}

torch::Tensor lyapunov_target(const torch::Tensor& cost, const torch::Tensor& done,
                              const torch::Tensor& next_lyapunov, double gamma) {
  return cost + gamma * (1.0 - done) * next_lyapunov;
}

torch::Tensor lyapunov_decrease(const torch::Tensor& next_lyapunov, const torch::Tensor& lyapunov,
                                const torch::Tensor& cost, double alpha3) {
  return (next_lyapunov - lyapunov.detach() + alpha3 * cost.detach()).mean();
}

LacAgent::LacAgent(const AgentSpec& spec, const LacOptions& options)
    : OffPolicyAgent(spec, options.common),
      lac_(options),
      critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      target_critic_(spec.observation_dim, spec.action_dim, options.common.critic),
      target_actor_(spec.observation_dim, spec.action_dim, options.common.actor),
      critic_optimizer_(*critic_, options.common.lr_critic),
      target_critic_parameters_(*target_critic_),
      target_actor_parameters_(*target_actor_),
      lambda_(options.lambda, options.common.lr_actor, 1.0),
      target_noise_(torch::empty({options.common.batch_size, spec.action_dim})),
      actor_noise_(torch::empty({2 * options.common.batch_size, spec.action_dim})) {
  torch::Generator init = agent_generator(spec.seed, "critic_init");
  critic_->network()->initialize(options.common.init, init);
  start_target_network(*target_critic_, *critic_);
  start_target_network(*target_actor_, *actor_);
}

std::unique_ptr<Agent> LacAgent::create(ConfigReader& block, const AgentSpec& spec) {
  return std::make_unique<LacAgent>(spec, LacOptions::from_config(block, spec.action_dim));
}

UpdateStats LacAgent::update() {
  const OffPolicyOptions& o = options_;
  lambda_.set_learning_rate(o.lr_actor * apply_learning_rate_decay(critic_optimizer_));
  const ReplayBatch& b = sample_batch();
  const int64_t n = o.batch_size;

  // 1. Critic target (no grad): a'' ~ π_θ'(s'), y = c + γ (1 - d) L_φ'(s', a'').
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    draw_noise(target_noise_);
    const auto next = target_actor_->sample(b.next_observation, target_noise_);
    target = lyapunov_target(b.cost, b.done,
                             target_critic_->forward(b.next_observation, next.action), o.gamma);
  }

  // 2. Critic loss J_L = mean((L_φ(s, a) - y)²); step the critic.
  const torch::Tensor lyapunov = critic_->forward(b.observation, b.action);
  const torch::Tensor critic_loss = (lyapunov - target).square().mean();
  critic_optimizer_.zero_grad();
  critic_loss.backward();
  critic_optimizer_.step();

  // 3. Δ = mean(L_φ(s', ã') - sg(L_φ(s, a)) + α3 c) with the current actor and critic;
  //    J_π = sg(λ) Δ + sg(β_H) mean(log π_θ(ã|s)); step only the actor. The actor runs once on
  //    [s; s']; sg(L_φ(s, a)) needs no graph, so only L_φ(s', ã') is back-propagated.
  draw_noise(actor_noise_);
  const auto sample = actor_->sample(torch::cat({b.observation, b.next_observation}), actor_noise_);
  const torch::Tensor log_prob = sample.log_prob.narrow(0, 0, n);
  torch::Tensor current_lyapunov;
  {
    torch::NoGradGuard no_grad;
    current_lyapunov = critic_->forward(b.observation, b.action);
  }
  torch::Tensor delta, actor_loss;
  {
    FrozenParameters frozen(*critic_);
    const torch::Tensor next_lyapunov =
        critic_->forward(b.next_observation, sample.action.narrow(0, n, n));
    delta = lyapunov_decrease(next_lyapunov, current_lyapunov, b.cost, lac_.alpha3);
    actor_loss = lambda_.value() * delta + entropy_weight_.value() * log_prob.mean();
    actor_optimizer_.zero_grad();
    actor_loss.backward();
    actor_optimizer_.step();
  }

  // 4. Entropy weight: J_β = -mean(log β_H · sg(log π + H̄)).
  const double mean_log_prob = log_prob.mean().item<double>();
  const double entropy_weight_loss = update_entropy_weight(mean_log_prob);
  // 5. Multiplier: J_λ = -log λ · sg(Δ).
  const double delta_value = delta.item<double>();
  const double lambda_loss = lambda_.update(delta_value);
  // 6. Targets of actor and critic.
  polyak_update(target_actor_parameters_, actor_optimizer_.parameters(), o.tau);
  polyak_update(target_critic_parameters_, critic_optimizer_.parameters(), o.tau);

  return {{"critic_loss", critic_loss.item<double>()},
          {"actor_loss", actor_loss.item<double>()},
          {"lyapunov", lyapunov.mean().item<double>()},
          {"lyapunov_decrease", delta_value},
          {"entropy", -mean_log_prob},
          {"lambda", lambda_.value()},
          {"lambda_loss", lambda_loss},
          {"entropy_weight", entropy_weight_.value()},
          {"entropy_weight_loss", entropy_weight_loss}};
}

double LacAgent::update_flops() const {
  // 2·in·out per layer and sample forward; ×1 for a pass without graph, ×3 where weight gradients
  // are computed (forward, input and weight gradients), ×2 through the frozen critic (forward,
  // input gradient).
  const double actor = 2.0 * actor_->network()->multiply_adds();
  const double critic = 2.0 * critic_->network()->multiply_adds();
  const double n = static_cast<double>(options_.batch_size);
  return n * (actor + critic)                                    // 1. target actor and critic on s'
         + 3.0 * n * critic                                      // 2. critic step
         + 3.0 * 2 * n * actor + n * critic + 2.0 * n * critic;  // 3. actor step on [s; s']
}

void LacAgent::save_state(torch::serialize::OutputArchive& archive) const {
  write_part(archive, "critic", *critic_);
  write_part(archive, "target_critic", *target_critic_);
  write_part(archive, "target_actor", *target_actor_);
  write_part(archive, "critic_optimizer", critic_optimizer_);
  write_part(archive, "lambda", lambda_);
}

void LacAgent::load_state(torch::serialize::InputArchive& archive) {
  read_part(archive, "critic", *critic_);
  read_part(archive, "target_critic", *target_critic_);
  read_part(archive, "target_actor", *target_actor_);
  read_part(archive, "critic_optimizer", critic_optimizer_);
  read_part(archive, "lambda", lambda_);
}

GUIDEDRL_REGISTER(AgentRegistry, "lac", &LacAgent::create);

}  // namespace guidedrl
