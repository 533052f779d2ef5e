#pragma once

#include <torch/script.h>

#include <string>

#include "policies/networks/squashed_gaussian_actor.h"

namespace guidedrl {

// Writes the deterministic policy observation [B, obs_dim] -> action_scale · tanh(mean)
// [B, action_dim] to `path` as a TorchScript module holding copies of the actor's parameters,
// runnable by torch::jit::load without this library (InputError when it cannot be written).
void export_deterministic_actor(const SquashedGaussianActorImpl& actor, double action_scale,
                                const std::string& path);

}  // namespace guidedrl
