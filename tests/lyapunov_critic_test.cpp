#include "policies/networks/lyapunov_critic.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"

using namespace guidedrl;

TEST_CASE("the Lyapunov critic is non-negative for any input") {
  at::set_num_threads(1);
  LyapunovCritic critic(16, 1, MlpOptions{{256, 256, 256}, Activation::kLeakyRelu});
  const torch::Tensor l = critic->forward(10.0 * torch::randn({1000, 16}), torch::randn({1000, 1}));
  CHECK(l.sizes() == torch::IntArrayRef({1000}));
  CHECK(l.min().item<double>() >= 0.0);
  CHECK(l.max().item<double>() > 0.0);
}

TEST_CASE("the Lyapunov critic is the sum of squares of its last hidden layer") {
  LyapunovCritic critic(2, 1, MlpOptions{{3, 2}, Activation::kLeakyRelu});
  torch::NoGradGuard no_grad;
  const auto& layers = critic->network()->layers();
  REQUIRE(layers.size() == 2);  // no output layer: L reads the last hidden layer
  layers[0]->weight.copy_(
      torch::tensor({{1.0f, -1.0f, 0.5f}, {0.0f, 2.0f, -1.0f}, {-1.0f, 0.0f, 1.0f}}));
  layers[0]->bias.copy_(torch::tensor({0.1f, -0.2f, 0.0f}));
  layers[1]->weight.copy_(torch::tensor({{1.0f, 1.0f, 0.0f}, {-2.0f, 0.5f, 1.0f}}));
  layers[1]->bias.copy_(torch::tensor({0.0f, 0.3f}));
  // s = (1, 2), a = 0.5:
  // h1 = leaky(1 - 2 + 0.25 + 0.1, 4 - 0.5 - 0.2, -1 + 0.5) = (-0.0065, 3.3, -0.005)
  // h2 = leaky(-0.0065 + 3.3, 0.013 + 1.65 - 0.005 + 0.3) = (3.2935, 1.958)
  const double h0 = 3.2935, h1 = 1.958;
  const double l =
      critic->forward(torch::tensor({{1.0f, 2.0f}}), torch::tensor({{0.5f}})).item<double>();
  CHECK(l == Approx(h0 * h0 + h1 * h1).epsilon(1e-6));
}
