#include "policies/networks/twin_q_critic.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"

using namespace guidedrl;

TEST_CASE("twin Q critics are two independent linear-output networks on [s, a]") {
  at::set_num_threads(1);
  TwinQCritic critic(4, 2, MlpOptions{{32, 32}, Activation::kRelu});
  auto gen = at::make_generator<at::CPUGeneratorImpl>(2);
  critic->q1()->initialize(Initialization::kTorchDefault, gen);
  critic->q2()->initialize(Initialization::kTorchDefault, gen);
  CHECK(critic->q1()->layers().front()->weight.size(1) == 6);
  CHECK(critic->q1()->layers().back()->weight.size(0) == 1);

  const torch::Tensor s = torch::randn({64, 4}), a = torch::rand({64, 2}) * 2 - 1;
  const auto [q1, q2] = critic->forward(s, a);
  CHECK(q1.sizes() == torch::IntArrayRef({64}));
  CHECK(torch::allclose(q1, critic->q1()->forward(torch::cat({s, a}, 1)).squeeze(1)));
  CHECK_FALSE(torch::allclose(q1, q2));
  // A linear output reaches negative values (unlike the Lyapunov critic).
  CHECK((q1 < 0).any().item<bool>());
}
