// LAC, following the sequential update of algorithms.md step by step.
#include "algorithms/lac/lac_agent.h"

#include <algorithm>
#include <vector>

#include "algorithms/common/agent_backend.h"
#include "algorithms/lac/lac_autograd.h"
#include "policies/fused/kernels/dense_kernels.h"
#include "policies/fused/row_buffers.h"

namespace guidedrl {

void lyapunov_target(const float* cost, const float* done, const float* next_lyapunov, int64_t n,
                     double gamma, float* target) {
  // In float, rounded after each operation as the tensor expression c + γ (1 - d) L' is.
  const float discount = static_cast<float>(gamma);
  for (int64_t i = 0; i < n; ++i)
    target[i] = cost[i] + discount * (1.0f - done[i]) * next_lyapunov[i];
}

double lyapunov_decrease(const float* next_lyapunov, const float* lyapunov, const float* cost,
                         int64_t n, double alpha3) {
  // The terms in float, rounded as the tensor expression L' - L + α3 c is; their mean by torch's
  // own reduction (its summation order), so that Δ is the expression's to the bit.
  std::vector<float> terms(static_cast<size_t>(n));
  const float weight = static_cast<float>(alpha3);
  for (int64_t i = 0; i < n; ++i) terms[i] = (next_lyapunov[i] - lyapunov[i]) + cost[i] * weight;
  return torch::from_blob(terms.data(), {n}).mean().item<double>();
}

LacAgent::LacAgent(const AgentSpec& spec, const LacOptions& options)
    : LacBase(spec, options),
      actor_optimizer_(*actor_, options.common.lr_actor),
      critic_optimizer_(*critic_, options.common.lr_critic),
      target_critic_parameters_(*target_critic_),
      target_actor_parameters_(*target_actor_),
      target_noise_(torch::empty({options.common.batch_size, spec.action_dim})),
      actor_noise_(torch::empty({2 * options.common.batch_size, spec.action_dim})),
      actor_pass_(*actor_->network(), 2 * options.common.batch_size),
      target_actor_pass_(*target_actor_->network(), options.common.batch_size),
      critic_pass_(*critic_->network(), options.common.batch_size),
      target_critic_pass_(*target_critic_->network(), options.common.batch_size),
      actor_sample_(spec.action_dim, options.common.actor, 2 * options.common.batch_size),
      target_sample_(spec.action_dim, options.common.actor, options.common.batch_size) {
  const int64_t n = options.common.batch_size, obs = spec.observation_dim, act = spec.action_dim;
  actor_input_.resize(2 * n * obs);
  joint_.resize(n * (obs + act));
  next_joint_.resize(joint_.size());
  lyapunov_.resize(n);
  target_.resize(n);
  next_lyapunov_.resize(n);
  current_lyapunov_.resize(n);
  d_lyapunov_.resize(n);
  d_critic_.resize(n * critic_pass_.output_dim());
  d_action_.resize(2 * n * act);
  d_log_prob_.resize(2 * n);
  d_heads_.resize(2 * n * 2 * act);
  checkpoint_actor_optimizer(actor_optimizer_);
  checkpoint_algorithm_part("critic_optimizer", critic_optimizer_);
}

namespace {

// ∂loss/∂h = ∂loss/∂L · 2h, per row.
void lyapunov_backward(const float* h, const float* d_lyapunov, int64_t rows, int64_t width,
                       float* d_h) {
  for (int64_t i = 0; i < rows; ++i) {
    for (int64_t j = 0; j < width; ++j)
      d_h[i * width + j] = 2.0f * d_lyapunov[i] * h[i * width + j];
  }
}

}  // namespace

UpdateStats LacAgent::update() {
  const OffPolicyOptions& o = options_;
  const double decay = learning_rate_decay();
  actor_optimizer_.set_learning_rate(o.lr_actor * decay);
  critic_optimizer_.set_learning_rate(o.lr_critic * decay);
  lambda_.set_learning_rate(o.lr_actor * decay);
  const ReplayBatch& b = sample_batch();
  const int64_t n = o.batch_size, obs = spec_.observation_dim, act = spec_.action_dim;
  const int64_t width = critic_pass_.output_dim();
  const float* s = rows::data(b.observation);
  const float* next_s = rows::data(b.next_observation);
  // The passes below are hand-written (MlpPass, SquashedGaussianPass); the comments give the
  // math, which tests/agent_reference_test.cpp holds to LacAutogradAgent.
  // Both noises are drawn up front, in the order the steps use them (the same random stream as
  // drawing each where it is used), next to the update's other tensor operations.
  draw_noise(target_noise_);
  draw_noise(actor_noise_);

  // 1. Critic target: a'' ~ π_θ'(s'), y = c + γ (1 - d) L_φ'(s', a''), where L = Σ_j h_j² of
  //    the critic's last layer h.
  target_sample_.sample(target_actor_pass_.forward(next_s, n), rows::data(target_noise_), n);
  rows::join(next_s, obs, target_sample_.action(), act, n, next_joint_.data());
  dense::row_sums_of_squares(target_critic_pass_.forward(next_joint_.data(), n), n, width,
                             next_lyapunov_.data());
  lyapunov_target(rows::data(b.cost), rows::data(b.done), next_lyapunov_.data(), n, o.gamma,
                  target_.data());
  const float* y = target_.data();

  // 2. Critic loss J_L = mean((L_φ(s, a) - y)²); step the critic.
  rows::join(s, obs, rows::data(b.action), act, n, joint_.data());
  const float* h = critic_pass_.forward(joint_.data(), n);
  dense::row_sums_of_squares(h, n, width, lyapunov_.data());
  double critic_loss = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    const float error = lyapunov_[i] - y[i];
    critic_loss += static_cast<double>(error) * error;
    d_lyapunov_[i] = 2.0f * error / static_cast<float>(n);  // ∂J_L/∂L
  }
  critic_loss /= static_cast<double>(n);
  lyapunov_backward(h, d_lyapunov_.data(), n, width, d_critic_.data());
  critic_pass_.backward(d_critic_.data(), true);
  // The critic's target is averaged in the same pass (step 6): nothing reads it before then.
  critic_optimizer_.step_and_average(target_critic_parameters_, o.tau);

  // 3. Δ = mean(L_φ(s', ã') - sg(L_φ(s, a)) + α3 c) with the current actor and critic;
  //    J_π = sg(λ) Δ + sg(β_H) mean(log π_θ(ã|s)); step only the actor. The actor runs once on
  //    [s; s']; the critic's weight gradients are not computed. Δ itself is taken in step 5,
  //    which is the first to need it.
  std::copy_n(s, n * obs, actor_input_.begin());
  std::copy_n(next_s, n * obs, actor_input_.begin() + n * obs);
  actor_sample_.sample(actor_pass_.forward(actor_input_.data(), 2 * n), rows::data(actor_noise_),
                       2 * n);
  dense::row_sums_of_squares(critic_pass_.forward(joint_.data(), n), n, width,
                             current_lyapunov_.data());
  rows::join(next_s, obs, actor_sample_.action() + n * act, act, n, next_joint_.data());
  const float* next_h = critic_pass_.forward(next_joint_.data(), n);
  dense::row_sums_of_squares(next_h, n, width, next_lyapunov_.data());
  const double lambda = lambda_.value(), beta = entropy_weight_.value();
  const double mean_log_prob = rows::mean(actor_sample_.log_prob(), n);
  // ∂J_π/∂L(s', ã') = λ/n back to ã' (the action columns of the critic's input); ∂J_π/∂log π =
  // β/n on the rows of s.
  std::fill_n(d_lyapunov_.begin(), n, static_cast<float>(lambda / n));
  lyapunov_backward(next_h, d_lyapunov_.data(), n, width, d_critic_.data());
  std::fill_n(d_action_.begin(), n * act, 0.0f);
  critic_pass_.backward(d_critic_.data(), false, d_action_.data() + n * act, obs, act);
  std::fill_n(d_log_prob_.begin(), n, static_cast<float>(beta / n));
  std::fill_n(d_log_prob_.begin() + n, n, 0.0f);
  actor_sample_.backward(d_action_.data(), d_log_prob_.data(), d_heads_.data());
  actor_pass_.backward(d_heads_.data(), true);
  actor_optimizer_.step_and_average(target_actor_parameters_, o.tau);  // and step 6's average

  // 4. Entropy weight: J_β = -mean(log β_H · sg(log π + H̄)).
  const double entropy_weight_loss = update_entropy_weight(mean_log_prob);
  // 5. Multiplier: J_λ = -log λ · sg(Δ).
  const double delta = lyapunov_decrease(next_lyapunov_.data(), current_lyapunov_.data(),
                                         rows::data(b.cost), n, lac_.alpha3);
  const double actor_loss = lambda * delta + beta * mean_log_prob;
  const double lambda_loss = lambda_.update(delta);
  // 6. Polyak averages of the targets: done in the optimiser steps above.

  return {{"critic_loss", critic_loss},
          {"actor_loss", actor_loss},
          {"lyapunov", rows::mean(lyapunov_.data(), n)},
          {"lyapunov_decrease", delta},
          {"entropy", -mean_log_prob},
          {"lambda", lambda_.value()},
          {"lambda_loss", lambda_loss},
          {"entropy_weight", entropy_weight_.value()},
          {"entropy_weight_loss", entropy_weight_loss}};
}

std::optional<double> LacAgent::update_flops() const {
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

GUIDEDRL_REGISTER(AgentRegistry, "lac",
                  (&create_with_backend<LacOptions, LacAgent, LacAutogradAgent>));

}  // namespace guidedrl
