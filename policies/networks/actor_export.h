#pragma once

#include <torch/script.h>

#include <string>

#include "policies/networks/squashed_gaussian_actor.h"

namespace guidedrl {

// The deterministic policy observation [B, obs_dim] -> action_scale · tanh(mean) [B, action_dim]
// as a TorchScript module holding copies of the actor's parameters: runnable by
// torch::jit::load without this library.
torch::jit::Module script_deterministic_actor(const SquashedGaussianActorImpl& actor,
                                              double action_scale);

// Writes script_deterministic_actor(...) to `path` (InputError when it cannot be written).
void export_deterministic_actor(const SquashedGaussianActorImpl& actor, double action_scale,
                                const std::string& path);

}  // namespace guidedrl
