#pragma once

#include <torch/torch.h>

namespace guidedrl {

// target <- (1 - tau) target + tau source, parameter by parameter (the modules must have the same
// architecture). tau = 1 copies exactly and tau = 0 leaves the target exactly unchanged.
void polyak_update(torch::nn::Module& target, const torch::nn::Module& source, double tau);

// Starts a target network: an exact copy of `source` whose parameters autograd never tracks.
void start_target_network(torch::nn::Module& target, const torch::nn::Module& source);

}  // namespace guidedrl
