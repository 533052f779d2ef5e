#pragma once

#include <torch/torch.h>

namespace guidedrl {

// torch::optim::Adam as the autograd updates use it.
void set_learning_rate(torch::optim::Adam& optimizer, double learning_rate);
// One optimiser step on `loss`: clear the gradients, back-propagate, step.
void minimise_step(torch::optim::Optimizer& optimizer, const torch::Tensor& loss);

}  // namespace guidedrl
