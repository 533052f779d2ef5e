#pragma once

#include <torch/torch.h>

#include <vector>

namespace guidedrl {

// Switches off gradients of a module's parameters for its lifetime, so that a loss of another
// network (the actor's through the critic) neither computes nor accumulates the critic's
// weight gradients. Gradients with respect to the inputs still flow.
class FrozenParameters {
 public:
  explicit FrozenParameters(torch::nn::Module& module) : parameters_(module.parameters()) {
    for (auto& p : parameters_) p.requires_grad_(false);
  }
  ~FrozenParameters() {
    for (auto& p : parameters_) p.requires_grad_(true);
  }
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  std::vector<torch::Tensor> parameters_;
};

}  // namespace guidedrl
