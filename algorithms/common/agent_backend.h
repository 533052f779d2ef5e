#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/agent.h"
#include "core/config.h"

namespace guidedrl {

// Reads agent.backend, which implementation of an algorithm's update trains it: "autograd" (the
// LibTorch autograd one, the reference), "fused" (the hand-written one) or "auto" (fused where
// the configuration is one it implements, else autograd). Returns whether the fused update runs.
// `unfused_keys` are the block's keys set to something the fused update does not implement;
// "fused" with one of them is an InputError naming the first.
bool read_fused_backend(ConfigReader& block, const std::vector<std::string>& unfused_keys);
// Reads agent.backend for an algorithm that has only an autograd update: "auto" or "autograd"
// (so that one sweep can set agent.backend across algorithms).
void read_autograd_backend(ConfigReader& block);

// The factory of an algorithm with a fused and an autograd update: reads its options, then
// agent.backend, and builds the update the backend picks.
template <class Options, class Fused, class Autograd>
std::unique_ptr<Agent> create_with_backend(ConfigReader& block, const AgentSpec& spec) {
  const Options options = Options::from_config(block, spec);
  if (read_fused_backend(block, options.unfused_keys())) {
    return std::make_unique<Fused>(spec, options);
  }
  return std::make_unique<Autograd>(spec, options);
}

}  // namespace guidedrl
