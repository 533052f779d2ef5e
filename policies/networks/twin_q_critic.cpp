#include "policies/networks/twin_q_critic.h"

namespace guidedrl {

TwinQCriticImpl::TwinQCriticImpl(int64_t observation_dim, int64_t action_dim,
                                 const MlpOptions& options)
    : q1_(register_module("q1", Mlp(observation_dim + action_dim, options, 1))),
      q2_(register_module("q2", Mlp(observation_dim + action_dim, options, 1))) {}

std::pair<torch::Tensor, torch::Tensor> TwinQCriticImpl::forward(const torch::Tensor& observation,
                                                                 const torch::Tensor& action) {
  const torch::Tensor input = torch::cat({observation, action}, -1);
  return {q1_->forward(input).squeeze(-1), q2_->forward(input).squeeze(-1)};
}

}  // namespace guidedrl
