#pragma once

#include <vector>

#include "policies/networks/squashed_gaussian_actor.h"

namespace guidedrl {

// The actor's heads for one observation, by matrix-vector products straight over its parameters:
// no tensor, no autograd and no allocation per call. This is the env-step path, where torch's
// per-op overhead would cost several times the arithmetic.
class SingleObservationActor {
 public:
  explicit SingleObservationActor(const SquashedGaussianActorImpl& actor);

  // Writes the mean and the clamped log-std (action_dim values each).
  void heads(const float* observation, float* mean, float* log_std);

 private:
  const SquashedGaussianActorImpl& actor_;
  std::vector<float> front_, back_;  // activations, ping-ponged between layers
};

}  // namespace guidedrl
