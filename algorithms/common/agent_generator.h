#pragma once

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cstdint>
#include <string_view>

#include "core/seeding.h"

namespace guidedrl {

// A private generator for one named random stream of an agent ("actor_init", "exploration", ...):
// separate streams, so that exploration does not shift with the batch size and vice versa.
inline torch::Generator agent_generator(uint64_t seed, std::string_view stream) {
  return at::make_generator<at::CPUGeneratorImpl>(derive_seed(seed, stream));
}

}  // namespace guidedrl
