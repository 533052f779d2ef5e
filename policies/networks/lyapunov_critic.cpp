#include "policies/networks/lyapunov_critic.h"

namespace guidedrl {

LyapunovCriticImpl::LyapunovCriticImpl(int64_t observation_dim, int64_t action_dim,
                                       const MlpOptions& options)
    : network_(register_module("network", Mlp(observation_dim + action_dim, options, 0))) {}

torch::Tensor LyapunovCriticImpl::forward(const torch::Tensor& observation,
                                          const torch::Tensor& action) {
  return forward_joint(torch::cat({observation, action}, -1));
}

torch::Tensor LyapunovCriticImpl::forward_joint(const torch::Tensor& observation_action) {
  return network_->forward(observation_action).square().sum(-1);
}

}  // namespace guidedrl
