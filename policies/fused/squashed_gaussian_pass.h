#pragma once

#include <cstdint>
#include <vector>

#include "policies/networks/squashed_gaussian_actor.h"

namespace guidedrl {

// SquashedGaussianActorImpl::sample on the heads of its network ([rows, 2A]: means, then raw
// log-stds), by hand, and its gradient with respect to those heads: the part of the agents'
// hand-written updates between the actor's network and its losses.
class SquashedGaussianPass {
 public:
  SquashedGaussianPass(int64_t action_dim, const SquashedGaussianOptions& options,
                       int64_t max_rows);

  // a = tanh(u), u = mean + exp(clamp(log_std)) · noise, and log π(a|s) per row.
  void sample(const float* heads, const float* noise, int64_t rows);
  const float* action() const { return action_.data(); }      // [rows, A]
  const float* log_prob() const { return log_prob_.data(); }  // [rows]

  // ∂loss/∂heads [rows, 2A] of the last sample() from ∂loss/∂a [rows, A] and ∂loss/∂log π
  // [rows].
  void backward(const float* d_action, const float* d_log_prob, float* d_heads) const;

 private:
  int64_t action_dim_;
  float log_std_min_, log_std_max_;
  const float* heads_ = nullptr;
  const float* noise_ = nullptr;
  int64_t rows_ = 0;
  std::vector<float> u_, log_std_, action_, log_prob_;
};

}  // namespace guidedrl
