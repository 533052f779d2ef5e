// The fused update path: flat parameter buffers, FlatAdam and its fused Polyak give what the
// straightforward per-tensor torch operations give, also across a checkpoint reload.
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <vector>

#include "agent_test_support.h"
#include "policies/networks/mlp.h"
#include "policies/optim/flat_adam.h"
#include "policies/optim/polyak.h"
#include "policies/optim/torch_adam.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

Mlp network(uint64_t seed) {
  torch::manual_seed(seed);
  return Mlp(7, MlpOptions{{32, 32}, Activation::kLeakyRelu}, 1);
}

// Zeroes the flat gradient buffer, re-binding the parameters first (as a step would).
void zero_grad(FlatAdam& adam) {
  FlatParameters& flat = adam.parameters();
  flat.bind();
  flat.gradients().zero_();
}

// One loss on a fixed random batch, so both copies see the same gradients at every step.
void backward_on(Mlp& net, const torch::Tensor& x, const torch::Tensor& y) {
  (net->forward(x) - y).square().mean().backward();
}

}  // namespace

TEST_CASE("FlatAdam follows torch::optim::Adam for 100 steps with a learning-rate change") {
  Mlp flat_net = network(1), reference_net = network(1);
  REQUIRE(max_parameter_difference(*flat_net, *reference_net) == 0.0);
  FlatAdam flat(*flat_net, 3e-3);
  torch::optim::Adam reference(reference_net->parameters(), torch::optim::AdamOptions(3e-3));
  torch::manual_seed(2);
  for (int step = 0; step < 100; ++step) {
    const torch::Tensor x = torch::randn({64, 7}), y = torch::randn({64, 1});
    if (step == 50) {
      flat.set_learning_rate(1e-3);
      set_learning_rate(reference, 1e-3);
    }
    zero_grad(flat);
    backward_on(flat_net, x, y);
    flat.step();
    reference.zero_grad();
    backward_on(reference_net, x, y);
    reference.step();
  }
  const double moved =
      (flat_net->parameters()[0] - network(1)->parameters()[0]).abs().max().item<double>();
  CHECK(moved > 1e-2);  // the networks did learn
  CHECK(max_parameter_difference(*flat_net, *reference_net) < 1e-5);
}

TEST_CASE("backward writes the flat gradient buffer, and bind() survives a module reload") {
  Mlp net = network(3);
  FlatAdam adam(*net, 1e-3);
  zero_grad(adam);
  backward_on(net, torch::randn({16, 7}), torch::randn({16, 1}));
  double from_parameters = 0;
  for (const auto& p : net->parameters()) from_parameters += p.grad().abs().sum().item<double>();
  CHECK(adam.parameters().gradients().abs().sum().item<double>() ==
        Approx(from_parameters).epsilon(1e-6));
  CHECK(from_parameters > 0);

  // Loading replaces the parameters' storage; the next step must use the loaded values.
  Mlp saved = network(4);
  torch::serialize::OutputArchive out;
  saved->save(out);
  std::stringstream bytes;
  out.save_to(bytes);
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  net->load(in);
  zero_grad(adam);
  CHECK(max_parameter_difference(*net, *saved) == 0.0);
  CHECK(adam.parameters().values().data_ptr<float>() == net->parameters()[0].data_ptr<float>());
  backward_on(net, torch::randn({16, 7}), torch::randn({16, 1}));
  CHECK(adam.parameters().gradients().abs().sum().item<double>() > 0);
}

TEST_CASE("the Polyak average fused into the Adam step equals step() then the per-tensor lerp_") {
  for (const double tau : {0.005, 0.7, 1.0}) {
    Mlp fused_net = network(5), plain_net = network(5);
    Mlp fused_target = network(6), plain_target = network(6);
    FlatAdam fused(*fused_net, 1e-2), plain(*plain_net, 1e-2);
    FlatParameters fused_target_flat(*fused_target);
    torch::manual_seed(7);
    for (int step = 0; step < 10; ++step) {
      const torch::Tensor x = torch::randn({32, 7}), y = torch::randn({32, 1});
      zero_grad(fused);
      backward_on(fused_net, x, y);
      fused.step_and_average(fused_target_flat, tau);
      zero_grad(plain);
      backward_on(plain_net, x, y);
      plain.step();
      polyak_update(*plain_target, *plain_net, tau);
    }
    INFO("tau = " << tau);
    CHECK(max_parameter_difference(*fused_net, *plain_net) == 0.0);
    CHECK(max_parameter_difference(*fused_target, *plain_target) == 0.0);
    CHECK(max_parameter_difference(*fused_target, *network(6)) > 0.0);
  }
}

TEST_CASE("FlatAdam's step and Polyak average are the same bit for bit on two threads") {
  // 68 097 parameters: above the pass's grain, so that two threads split the buffer.
  const auto wide = [](uint64_t seed) {
    torch::manual_seed(seed);
    return Mlp(7, MlpOptions{{256, 256}, Activation::kLeakyRelu}, 1);
  };
  const int threads = at::get_num_threads();
  std::vector<Mlp> nets, targets;
  for (const int t : {1, 2}) {
    at::set_num_threads(t);
    Mlp net = wide(8), target = wide(9);
    FlatAdam adam(*net, 1e-2);
    FlatParameters target_flat(*target);
    torch::manual_seed(10);
    for (int step = 0; step < 5; ++step) {
      // Gradients drawn, not back-propagated: torch's own passes may sum in another order on
      // two threads.
      FlatParameters& flat = adam.parameters();
      flat.bind();
      flat.gradients().copy_(torch::randn({flat.size()}));
      adam.step_and_average(target_flat, 0.3);
    }
    nets.push_back(net);
    targets.push_back(target);
  }
  at::set_num_threads(threads);
  CHECK(max_parameter_difference(*nets[0], *nets[1]) == 0.0);
  CHECK(max_parameter_difference(*targets[0], *targets[1]) == 0.0);
  CHECK(max_parameter_difference(*nets[0], *wide(8)) > 0.0);
  CHECK(max_parameter_difference(*targets[0], *wide(9)) > 0.0);
}
