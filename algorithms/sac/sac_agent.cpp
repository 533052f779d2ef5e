// SAC v2, following algorithms.md step by step.
#include "algorithms/sac/sac_agent.h"

#include <algorithm>
#include <cmath>

#include "algorithms/common/agent_backend.h"
#include "algorithms/sac/sac_autograd.h"
#include "policies/fused/row_buffers.h"

namespace guidedrl {

void soft_q_target(const float* reward, const float* done, const float* next_q1,
                   const float* next_q2, const float* next_log_prob, int64_t n,
                   double entropy_weight, double gamma, float* target) {
  // In float, rounded after each operation as the tensor expression is; min propagates NaN.
  const float discount = static_cast<float>(gamma), beta = static_cast<float>(entropy_weight);
  for (int64_t i = 0; i < n; ++i) {
    const float q1 = next_q1[i], q2 = next_q2[i];
    const float q = q1 < q2 || std::isnan(q1) ? q1 : q2;
    target[i] = reward[i] + discount * (1.0f - done[i]) * (q - beta * next_log_prob[i]);
  }
}

SacAgent::SacAgent(const AgentSpec& spec, const SacOptions& options)
    : SacBase(spec, options),
      actor_optimizer_(*actor_, options.common.lr_actor),
      critic_optimizer_(*critic_, options.common.lr_critic),
      target_critic_parameters_(*target_critic_),
      target_noise_(torch::empty({options.common.batch_size, spec.action_dim})),
      actor_noise_(torch::empty({options.common.batch_size, spec.action_dim})),
      actor_pass_(*actor_->network(), options.common.batch_size),
      q1_pass_(*critic_->q1(), options.common.batch_size),
      q2_pass_(*critic_->q2(), options.common.batch_size),
      target_q1_pass_(*target_critic_->q1(), options.common.batch_size),
      target_q2_pass_(*target_critic_->q2(), options.common.batch_size),
      actor_sample_(spec.action_dim, options.common.actor, options.common.batch_size),
      target_sample_(spec.action_dim, options.common.actor, options.common.batch_size) {
  const int64_t n = options.common.batch_size, obs = spec.observation_dim, act = spec.action_dim;
  joint_.resize(n * (obs + act));
  next_joint_.resize(joint_.size());
  target_.resize(n);
  d_q1_.resize(n);
  d_q2_.resize(n);
  d_log_prob_.resize(n);
  d_action_.resize(n * act);
  d_action2_.resize(n * act);
  d_heads_.resize(n * 2 * act);
  checkpoint_actor_optimizer(actor_optimizer_);
  checkpoint_algorithm_part("critic_optimizer", critic_optimizer_);
}

UpdateStats SacAgent::update() {
  const OffPolicyOptions& o = options_;
  const double decay = learning_rate_decay();
  actor_optimizer_.set_learning_rate(o.lr_actor * decay);
  critic_optimizer_.set_learning_rate(o.lr_critic * decay);
  const ReplayBatch& b = sample_batch();
  const double beta = entropy_weight_.value();
  const int64_t n = o.batch_size, obs = spec_.observation_dim, act = spec_.action_dim;
  const float* s = rows::data(b.observation);
  const float* next_s = rows::data(b.next_observation);
  // Hand-written passes (MlpPass, SquashedGaussianPass), held to SacAutogradAgent by
  // tests/agent_reference_test.cpp.
  // Both noises are drawn up front, in the order the steps use them (the same random stream as
  // drawing each where it is used), next to the update's other tensor operations.
  draw_noise(target_noise_);
  draw_noise(actor_noise_);

  // 1. Target: a' ~ π_θ(s'), y = r + γ (1 - d) (min_j Q̄_j(s', a') - β_H log π(a'|s')).
  target_sample_.sample(actor_pass_.forward(next_s, n), rows::data(target_noise_), n);
  rows::join(next_s, obs, target_sample_.action(), act, n, next_joint_.data());
  const float* next_q1 = target_q1_pass_.forward(next_joint_.data(), n);
  soft_q_target(rows::data(b.reward), rows::data(b.done), next_q1,
                target_q2_pass_.forward(next_joint_.data(), n), target_sample_.log_prob(), n, beta,
                o.gamma, target_.data());
  const float* y = target_.data();

  // 2. Critic loss Σ_j mean((Q_j(s, a) - y)²); one optimiser for both.
  rows::join(s, obs, rows::data(b.action), act, n, joint_.data());
  const float* q1 = q1_pass_.forward(joint_.data(), n);
  const float* q2 = q2_pass_.forward(joint_.data(), n);
  double critic_loss1 = 0.0, critic_loss2 = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    const float e1 = q1[i] - y[i], e2 = q2[i] - y[i];
    critic_loss1 += static_cast<double>(e1) * e1;
    critic_loss2 += static_cast<double>(e2) * e2;
    d_q1_[i] = 2.0f * e1 / static_cast<float>(n);
    d_q2_[i] = 2.0f * e2 / static_cast<float>(n);
  }
  const double critic_loss = (critic_loss1 + critic_loss2) / static_cast<double>(n);
  q1_pass_.backward(d_q1_.data(), true);
  q2_pass_.backward(d_q2_.data(), true);
  // The critics' target is averaged in the same pass (step 5): nothing reads it before then.
  critic_optimizer_.step_and_average(target_critic_parameters_, o.tau);

  // 3. Actor loss mean(sg(β_H) log π(ã|s) - min_j Q_j(s, ã)), ã reparameterised; the critics'
  //    weight gradients are not computed.
  actor_sample_.sample(actor_pass_.forward(s, n), rows::data(actor_noise_), n);
  rows::join(s, obs, actor_sample_.action(), act, n, next_joint_.data());
  const float* a1 = q1_pass_.forward(next_joint_.data(), n);
  const float* a2 = q2_pass_.forward(next_joint_.data(), n);
  double q_sum = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    // torch::min's gradient: to the smaller one, split evenly on a tie.
    const float g = -1.0f / static_cast<float>(n);
    d_q1_[i] = a1[i] < a2[i] ? g : a1[i] == a2[i] ? 0.5f * g : 0.0f;
    d_q2_[i] = a2[i] < a1[i] ? g : a1[i] == a2[i] ? 0.5f * g : 0.0f;
    q_sum += std::min(a1[i], a2[i]);
  }
  const double mean_q = q_sum / static_cast<double>(n);
  const double mean_log_prob = rows::mean(actor_sample_.log_prob(), n);
  const double actor_loss = beta * mean_log_prob - mean_q;
  q1_pass_.backward(d_q1_.data(), false, d_action_.data(), obs, act);
  q2_pass_.backward(d_q2_.data(), false, d_action2_.data(), obs, act);
  for (int64_t k = 0; k < n * act; ++k) d_action_[k] += d_action2_[k];
  std::fill_n(d_log_prob_.begin(), n, static_cast<float>(beta / n));
  actor_sample_.backward(d_action_.data(), d_log_prob_.data(), d_heads_.data());
  actor_pass_.backward(d_heads_.data(), true);
  actor_optimizer_.step();

  // 4. Entropy weight: J_β = -mean(log β_H · sg(log π + H̄)).
  const double entropy_weight_loss = update_entropy_weight(mean_log_prob);
  // 5. Polyak on the critics: done in the critic step above.

  return {{"critic_loss", critic_loss},
          {"actor_loss", actor_loss},
          {"q", mean_q},
          {"entropy", -mean_log_prob},
          {"entropy_weight", entropy_weight_.value()},
          {"entropy_weight_loss", entropy_weight_loss}};
}

std::optional<double> SacAgent::update_flops() const {
  // Counted as LacAgent::update_flops: ×1 forward only, ×3 with weight gradients, ×2 through the
  // frozen critics.
  const double actor = 2.0 * actor_->network()->multiply_adds();
  const double critics = 2.0 * (critic_->q1()->multiply_adds() + critic_->q2()->multiply_adds());
  const double n = static_cast<double>(options_.batch_size);
  return n * (actor + critics)                   // 1. actor and target critics on s'
         + 3.0 * n * critics                     // 2. critic step
         + 3.0 * n * actor + 2.0 * n * critics;  // 3. actor step
}

GUIDEDRL_REGISTER(AgentRegistry, "sac",
                  (&create_with_backend<SacOptions, SacAgent, SacAutogradAgent>));

}  // namespace guidedrl
