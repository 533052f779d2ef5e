// The hand-written passes of the agents' updates (MlpPass, SquashedGaussianPass) against autograd
// on the torch modules they mirror, for every activation, with and without an output layer.
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <vector>

#include "policies/fused/flat_parameters.h"
#include "policies/fused/mlp_pass.h"
#include "policies/fused/squashed_gaussian_pass.h"

using namespace guidedrl;

namespace {

torch::Generator generator(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

std::vector<float> values(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

torch::Tensor tensor(const float* data, std::vector<int64_t> sizes) {
  return torch::from_blob(const_cast<float*>(data), sizes).clone();
}

double max_difference(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

}  // namespace

TEST_CASE("MlpPass gives MlpImpl's output, weight gradients and chosen input gradients") {
  const auto activation = GENERATE(Activation::kLeakyRelu, Activation::kRelu, Activation::kTanh);
  const int64_t output_dim = GENERATE(0, 3);
  INFO("activation " << static_cast<int>(activation) << ", output layer " << output_dim);
  Mlp network(5, MlpOptions{{16, 8}, activation}, output_dim);
  auto init = generator(3);
  network->initialize(Initialization::kTorchDefault, init);
  FlatParameters flat(*network);  // the agents' layout: gradients are views into one buffer
  const int64_t rows = 7, width = output_dim > 0 ? output_dim : 8;
  auto draw = generator(4);
  const torch::Tensor x = torch::randn({rows, 5}, draw).requires_grad_(true);
  const torch::Tensor upstream = torch::randn({rows, width}, draw);

  const torch::Tensor y = network->forward(x);
  (y * upstream).sum().backward();
  std::vector<torch::Tensor> expected;
  for (const auto& p : network->parameters()) expected.push_back(p.grad().clone());
  flat.gradients().fill_(7.0f);  // the pass replaces what the buffer holds: no zero_grad()

  MlpPass pass(*network, rows);
  const std::vector<float> input = values(x);
  const float* output = pass.forward(input.data(), rows);
  CHECK(max_difference(tensor(output, {rows, width}), y) < 1e-6);
  std::vector<float> d_output = values(upstream), d_input(rows * 2);
  pass.backward(d_output.data(), true, d_input.data(), 3, 2);  // columns 3 and 4 of x
  const auto parameters = network->parameters();
  for (size_t i = 0; i < parameters.size(); ++i) {
    INFO("parameter " << i);
    CHECK(max_difference(parameters[i].grad(), expected[i]) < 1e-5);
  }
  CHECK(max_difference(tensor(d_input.data(), {rows, 2}), x.grad().narrow(1, 3, 2)) < 1e-6);

  SECTION("without weight gradients the parameters' gradients stay untouched") {
    flat.gradients().fill_(7.0f);
    pass.forward(input.data(), rows);
    d_output = values(upstream);
    pass.backward(d_output.data(), false, d_input.data(), 0, 2);
    CHECK((flat.gradients() == 7.0f).all().item<bool>());
    CHECK(max_difference(tensor(d_input.data(), {rows, 2}), x.grad().narrow(1, 0, 2)) < 1e-6);
  }
}

TEST_CASE("SquashedGaussianPass samples as the actor does and back-propagates to its heads") {
  const int64_t rows = 64, action_dim = 2;
  SquashedGaussianOptions options;
  options.log_std_min = -2.0;
  options.log_std_max = 0.5;
  auto draw = generator(5);
  // Raw log-stds on both sides of the clamp, so that its gradient mask is exercised.
  const torch::Tensor heads =
      (2.0 * torch::randn({rows, 2 * action_dim}, draw)).requires_grad_(true);
  const torch::Tensor noise = torch::randn({rows, action_dim}, draw);
  const torch::Tensor d_action = torch::randn({rows, action_dim}, draw);
  const torch::Tensor d_log_prob = torch::randn({rows}, draw);

  const torch::Tensor mean = heads.narrow(1, 0, action_dim);
  const torch::Tensor log_std =
      heads.narrow(1, action_dim, action_dim).clamp(options.log_std_min, options.log_std_max);
  const torch::Tensor u = mean + torch::exp(log_std) * noise;
  const torch::Tensor action = torch::tanh(u);
  const torch::Tensor log_prob = squashed_gaussian_log_prob(u, mean, log_std);
  ((action * d_action).sum() + (log_prob * d_log_prob).sum()).backward();

  SquashedGaussianPass pass(action_dim, options, rows);
  const std::vector<float> h = values(heads), eps = values(noise);
  pass.sample(h.data(), eps.data(), rows);
  CHECK(max_difference(tensor(pass.action(), {rows, action_dim}), action) < 1e-6);
  CHECK(max_difference(tensor(pass.log_prob(), {rows}), log_prob) < 1e-5);
  const std::vector<float> da = values(d_action), dl = values(d_log_prob);
  std::vector<float> d_heads(rows * 2 * action_dim);
  pass.backward(da.data(), dl.data(), d_heads.data());
  const torch::Tensor expected = heads.grad();
  CHECK(max_difference(tensor(d_heads.data(), {rows, 2 * action_dim}), expected) < 1e-4);
  // Some raw log-stds lay outside the clamp: their gradient is exactly zero in both.
  CHECK((expected.narrow(1, action_dim, action_dim) == 0).sum().item<int64_t>() > 0);
}
