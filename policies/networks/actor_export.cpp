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

// The deterministic policy observation [B, obs_dim] -> action_scale · tanh(first action_dim
// outputs) [B, action_dim] as a TorchScript module holding copies of the network's parameters:
// runnable by torch::jit::load without this library.
torch::jit::Module script_tanh_policy(const MlpImpl& network, int64_t action_dim,
                                      double action_scale,
                                      const std::optional<InputStandardization>& input) {
  torch::jit::Module module("GuidedRLDeterministicActor");
  const auto& layers = network.layers();
  std::string body = "    x = observation\n";
  if (input) {
    module.register_buffer("input_mean", input->mean.detach().clone());
    module.register_buffer("input_scale", input->scale.detach().clone());
    body += fmt::format("    x = torch.clamp((x - self.input_mean) / self.input_scale, {0}, {1})\n",
                        -input->clip, input->clip);
  }
  for (size_t i = 0; i < layers.size(); ++i) {
    module.register_parameter(fmt::format("weight{}", i), layers[i]->weight.detach().clone(),
                              false);
    module.register_parameter(fmt::format("bias{}", i), layers[i]->bias.detach().clone(), false);
    const std::string linear = fmt::format("torch.linear(x, self.weight{0}, self.bias{0})", i);
    const bool hidden = i + 1 < layers.size();
    body += "    x = " + (hidden ? activation_source(network.activation(), linear) : linear) + "\n";
  }
  module.define(
      fmt::format("def forward(self, observation: Tensor) -> Tensor:\n{}"
                  "    return torch.tanh(x[:, 0:{}]) * {}\n",
                  body, action_dim, action_scale));
  module.eval();
  return module;
}

}  // namespace

void export_deterministic_actor(const SquashedGaussianActorImpl& actor, double action_scale,
                                const std::string& path,
                                const std::optional<InputStandardization>& input) {
  export_tanh_policy(*actor.network(), actor.action_dim(), action_scale, path, input);
}

void export_tanh_policy(const MlpImpl& network, int64_t action_dim, double action_scale,
                        const std::string& path, const std::optional<InputStandardization>& input) {
  torch::jit::Module module = script_tanh_policy(network, action_dim, action_scale, input);
  try {
    module.save(path);
  } catch (const c10::Error& e) {
    throw InputError(path + ": cannot write the exported policy (does its directory exist?)");
  }
}

}  // namespace guidedrl
