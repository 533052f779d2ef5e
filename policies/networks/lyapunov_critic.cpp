#include "policies/networks/lyapunov_critic.h"

namespace guidedrl {

LyapunovCriticImpl::LyapunovCriticImpl(int64_t observation_dim, int64_t action_dim,
                                       const MlpOptions& options, LyapunovOutput output)
    : network_(register_module("network", Mlp(observation_dim + action_dim, options,
                                              output == LyapunovOutput::kSumOfSquares ? 0 : 1))),
      output_(output) {}

torch::Tensor LyapunovCriticImpl::forward(const torch::Tensor& observation,
                                          const torch::Tensor& action) {
  const torch::Tensor out = network_->forward(torch::cat({observation, action}, -1));
  switch (output_) {
    case LyapunovOutput::kSumOfSquares:
      return out.square().sum(-1);
    case LyapunovOutput::kScalar:
      return out.squeeze(-1);
    case LyapunovOutput::kSoftplus:
      return torch::softplus(out.squeeze(-1));
  }
  return out;
}

}  // namespace guidedrl
