#include "policies/networks/actor_export.h"

#include <fmt/format.h>

#include "core/error.h"

namespace guidedrl {

namespace {

std::string activation_source(Activation activation, const std::string& x) {
  switch (activation) {
    case Activation::kLeakyRelu:
      return fmt::format("torch.leaky_relu({}, {})", x, kLeakyReluSlope);
    case Activation::kRelu:
      return fmt::format("torch.relu({})", x);
    case Activation::kTanh:
      return fmt::format("torch.tanh({})", x);
  }
  return x;
}

// The deterministic policy observation [B, obs_dim] -> action_scale · tanh(mean) [B, action_dim]
// as a TorchScript module holding copies of the actor's parameters: runnable by
// torch::jit::load without this library.
torch::jit::Module script_deterministic_actor(const SquashedGaussianActorImpl& actor,
                                              double action_scale) {
  torch::jit::Module module("GuidedRLDeterministicActor");
  const auto& layers = actor.network()->layers();
  std::string body = "    x = observation\n";
  for (size_t i = 0; i < layers.size(); ++i) {
    module.register_parameter(fmt::format("weight{}", i), layers[i]->weight.detach().clone(),
                              false);
    module.register_parameter(fmt::format("bias{}", i), layers[i]->bias.detach().clone(), false);
    const std::string linear = fmt::format("torch.linear(x, self.weight{0}, self.bias{0})", i);
    const bool hidden = i + 1 < layers.size();
    body +=
        "    x = " + (hidden ? activation_source(actor.network()->activation(), linear) : linear) +
        "\n";
  }
  module.define(
      fmt::format("def forward(self, observation: Tensor) -> Tensor:\n{}"
                  "    return torch.tanh(x[:, 0:{}]) * {}\n",
                  body, actor.action_dim(), action_scale));
  module.eval();
  return module;
}

}  // namespace

void export_deterministic_actor(const SquashedGaussianActorImpl& actor, double action_scale,
                                const std::string& path) {
  torch::jit::Module module = script_deterministic_actor(actor, action_scale);
  try {
    module.save(path);
  } catch (const c10::Error& e) {
    throw InputError(path + ": cannot write the exported policy (does its directory exist?)");
  }
}

}  // namespace guidedrl
