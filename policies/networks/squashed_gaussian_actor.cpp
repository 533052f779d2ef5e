#include "policies/networks/squashed_gaussian_actor.h"

#include <fmt/format.h>

#include <cmath>

namespace guidedrl {

SquashedGaussianOptions SquashedGaussianOptions::from_config(
    ConfigReader& block, const SquashedGaussianOptions& defaults) {
  SquashedGaussianOptions o;
  o.network = MlpOptions::from_config(block, defaults.network);
  // A crossed pair is reported on the bound that was set, not on the one left at its default.
  const bool min_set = block.has("log_std_min") && !block.has("log_std_max");
  o.log_std_min = block.number("log_std_min", defaults.log_std_min);
  o.log_std_max = block.number("log_std_max", defaults.log_std_max);
  if (o.log_std_max <= o.log_std_min) {
    if (min_set) {
      block.fail("log_std_min", fmt::format("expected a number < {} = {}",
                                            block.key_path("log_std_max"), o.log_std_max));
    }
    block.fail("log_std_max", fmt::format("expected a number > {} = {}",
                                          block.key_path("log_std_min"), o.log_std_min));
  }
  return o;
}

torch::Tensor tanh_log_det(const torch::Tensor& u) {
  return 2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u));
}

torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                                         const torch::Tensor& log_std) {
  const double half_log_two_pi = 0.5 * std::log(2.0 * M_PI);
  const torch::Tensor z = (u - mean) * torch::exp(-log_std);
  const torch::Tensor log_normal = -0.5 * z.square() - log_std - half_log_two_pi;
  return (log_normal - tanh_log_det(u)).sum(-1);
}

SquashedGaussianActorImpl::SquashedGaussianActorImpl(int64_t observation_dim, int64_t action_dim,
                                                     const SquashedGaussianOptions& options)
    : network_(register_module("network", Mlp(observation_dim, options.network, 2 * action_dim))),
      action_dim_(action_dim),
      options_(options) {}

std::pair<torch::Tensor, torch::Tensor> SquashedGaussianActorImpl::distribution(
    const torch::Tensor& observation) {
  const torch::Tensor heads = network_->forward(observation);
  return {
      heads.narrow(-1, 0, action_dim_),
      heads.narrow(-1, action_dim_, action_dim_).clamp(options_.log_std_min, options_.log_std_max)};
}

SquashedGaussianActorImpl::Sample SquashedGaussianActorImpl::sample(
    const torch::Tensor& observation, const torch::Tensor& noise) {
  auto [mean, log_std] = distribution(observation);
  const torch::Tensor u = mean + torch::exp(log_std) * noise;
  return {torch::tanh(u), squashed_gaussian_log_prob(u, mean, log_std)};
}

torch::Tensor SquashedGaussianActorImpl::deterministic(const torch::Tensor& observation) {
  return torch::tanh(distribution(observation).first);
}

}  // namespace guidedrl
