#include "policies/optim/polyak.h"

#include <stdexcept>

namespace guidedrl {

void polyak_update(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> to = target.parameters();
  const std::vector<torch::Tensor> from = source.parameters();
  if (to.size() != from.size()) {
    throw std::logic_error("polyak_update: modules with different parameter lists");
  }
  // lerp_ computes end - (end - self)(1 - w) for w >= 0.5, so w = 1 and w = 0 are exact.
  for (size_t i = 0; i < to.size(); ++i) to[i].lerp_(from[i], tau);
}

void start_target_network(torch::nn::Module& target, const torch::nn::Module& source) {
  polyak_update(target, source, 1.0);
  for (auto& p : target.parameters()) p.requires_grad_(false);
}

}  // namespace guidedrl
