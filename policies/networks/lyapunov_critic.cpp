#include "policies/networks/lyapunov_critic.h"

namespace guidedrl {

LyapunovCriticImpl::LyapunovCriticImpl(int64_t observation_dim, int64_t action_dim,
                                       const MlpOptions& options)
    : network_(register_module("network", Mlp(observation_dim + action_dim, options, 0))) {}

torch::Tensor LyapunovCriticImpl::forward(const torch::Tensor& observation,
                                          const torch::Tensor& action) {
  return network_->forward(torch::cat({observation, action}, -1)).square().sum(-1);
}

}  // namespace guidedrl
