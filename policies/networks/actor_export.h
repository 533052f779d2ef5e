#pragma once

#include <torch/script.h>

#include <optional>
#include <string>

#include "policies/networks/squashed_gaussian_actor.h"

namespace guidedrl {

// x -> clamp((x - mean) / scale, -clip, clip), applied to the observation before the network.
struct InputStandardization {
  torch::Tensor mean, scale;  // [observation_dim]
  double clip = 10.0;
};

// Writes the deterministic policy observation [B, obs_dim] -> action_scale · tanh(mean)
// [B, action_dim] to `path` as a TorchScript module holding copies of the actor's parameters,
// runnable by torch::jit::load without this library (InputError when it cannot be written).
void export_deterministic_actor(const SquashedGaussianActorImpl& actor, double action_scale,
                                const std::string& path,
                                const std::optional<InputStandardization>& input = std::nullopt);
// The same for a deterministic actor whose network's first action_dim outputs are the
// pre-squash action: observation -> action_scale · tanh(network(observation)[:, :action_dim]).
void export_tanh_policy(const MlpImpl& network, int64_t action_dim, double action_scale,
                        const std::string& path,
                        const std::optional<InputStandardization>& input = std::nullopt);

}  // namespace guidedrl
