#include "policies/networks/mlp.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "agent_test_support.h"
#include "core/error.h"

using namespace guidedrl;
using guidedrl::testing::json_document;

namespace {

torch::Generator generator(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

}  // namespace

TEST_CASE("an MLP stacks activated hidden layers and a linear output layer") {
  Mlp mlp(3, MlpOptions{{4, 5}, Activation::kRelu}, 2);
  auto gen = generator(1);
  mlp->initialize(Initialization::kTorchDefault, gen);
  REQUIRE(mlp->layers().size() == 3);
  CHECK(mlp->layers()[0]->weight.sizes() == torch::IntArrayRef({4, 3}));
  CHECK(mlp->layers()[1]->weight.sizes() == torch::IntArrayRef({5, 4}));
  CHECK(mlp->layers()[2]->weight.sizes() == torch::IntArrayRef({2, 5}));
  CHECK(mlp->multiply_adds() == 3 * 4 + 4 * 5 + 5 * 2);

  const torch::Tensor x = torch::tensor({{0.5f, -1.0f, 2.0f}, {-3.0f, 0.25f, 1.0f}});
  const auto& l = mlp->layers();
  torch::Tensor h = torch::relu(x.matmul(l[0]->weight.t()) + l[0]->bias);
  h = torch::relu(h.matmul(l[1]->weight.t()) + l[1]->bias);
  const torch::Tensor expected = h.matmul(l[2]->weight.t()) + l[2]->bias;
  CHECK(torch::allclose(mlp->forward(x), expected, 1e-6, 1e-6));
}

TEST_CASE("without an output layer the last hidden layer is activated") {
  Mlp mlp(2, MlpOptions{{8}, Activation::kTanh}, 0);
  CHECK_FALSE(mlp->has_output_layer());
  const torch::Tensor y = mlp->forward(torch::full({16, 2}, 100.0f));
  CHECK(y.abs().max().item<float>() <= 1.0f);
  const auto& layer = mlp->layers()[0];
  CHECK(torch::allclose(
      y, torch::tanh(torch::linear(torch::full({16, 2}, 100.0f), layer->weight, layer->bias))));

  Mlp leaky(1, MlpOptions{{1}, Activation::kLeakyRelu}, 0);
  torch::NoGradGuard no_grad;
  leaky->layers()[0]->weight.fill_(1.0);
  leaky->layers()[0]->bias.zero_();
  CHECK(leaky->forward(torch::tensor({{-2.0f}})).item<float>() == Approx(-0.02));
}

TEST_CASE("initialisations draw from their distributions with the private generator") {
  const MlpOptions options{{256, 256}, Activation::kRelu};
  SECTION("torch_default: U(±1/sqrt(fan_in)) for weights and biases") {
    Mlp mlp(64, options, 1);
    auto gen = generator(3);
    mlp->initialize(Initialization::kTorchDefault, gen);
    const torch::Tensor w = mlp->layers()[1]->weight;
    const double bound = 1.0 / std::sqrt(256.0);
    CHECK(w.abs().max().item<double>() <= bound);
    CHECK(w.std().item<double>() == Approx(bound / std::sqrt(3.0)).epsilon(0.02));
    CHECK(mlp->layers()[1]->bias.abs().max().item<double>() <= bound);
    CHECK(mlp->layers()[1]->bias.abs().max().item<double>() > 0.5 * bound);
  }
  SECTION("xavier_uniform: U(±gain·sqrt(6/(fan_in+fan_out))), zero biases") {
    Mlp mlp(64, options, 1);
    auto gen = generator(3);
    mlp->initialize(Initialization::kXavierUniform, gen);
    const double bound = std::sqrt(2.0) * std::sqrt(6.0 / (64 + 256));
    const torch::Tensor w = mlp->layers()[0]->weight;
    CHECK(w.abs().max().item<double>() <= bound);
    CHECK(w.abs().max().item<double>() > 0.99 * bound);
    CHECK(mlp->layers()[0]->bias.abs().max().item<double>() == 0.0);
    // The output layer uses gain 1.
    const double output_bound = std::sqrt(6.0 / (256 + 1));
    CHECK(mlp->layers()[2]->weight.abs().max().item<double>() <= output_bound);
  }
  SECTION("orthogonal: W Wᵀ = gain² I for a wide and Wᵀ W = gain² I for a tall matrix") {
    Mlp mlp(512, MlpOptions{{64}, Activation::kTanh}, 300);
    auto gen = generator(3);
    mlp->initialize(Initialization::kOrthogonal, gen);
    const double gain = 5.0 / 3.0;
    const torch::Tensor wide = mlp->layers()[0]->weight;  // [64, 512]
    CHECK(torch::allclose(wide.matmul(wide.t()), gain * gain * torch::eye(64), 1e-4, 1e-4));
    const torch::Tensor tall = mlp->layers()[1]->weight;  // [300, 64], gain 1
    CHECK(torch::allclose(tall.t().matmul(tall), torch::eye(64), 1e-4, 1e-4));
  }
}

TEST_CASE("the same seed gives the same network, another seed another") {
  const MlpOptions options{{32}, Activation::kLeakyRelu};
  Mlp a(4, options, 2), b(4, options, 2), c(4, options, 2);
  auto g1 = generator(7), g2 = generator(7), g3 = generator(8);
  a->initialize(Initialization::kTorchDefault, g1);
  b->initialize(Initialization::kTorchDefault, g2);
  c->initialize(Initialization::kTorchDefault, g3);
  for (size_t i = 0; i < a->layers().size(); ++i) {
    CHECK(torch::equal(a->layers()[i]->weight, b->layers()[i]->weight));
    CHECK_FALSE(torch::equal(a->layers()[i]->weight, c->layers()[i]->weight));
  }
}

TEST_CASE("network blocks read widths and activation, echo defaults and reject bad values") {
  auto doc = json_document(R"({"actor": {"widths": [64, 32]}, "bad": {"activation": "reLU"},
                              "frac": {"widths": [64.5]}})");
  ConfigReader actor = doc.reader("actor");
  const MlpOptions o = MlpOptions::from_config(actor, MlpOptions{{256}, Activation::kTanh});
  CHECK(o.widths == std::vector<int64_t>{64, 32});
  CHECK(o.activation == Activation::kTanh);
  CHECK(doc.root["actor"]["activation"] == "tanh");

  ConfigReader bad = doc.reader("bad");
  CHECK_THROWS_WITH(MlpOptions::from_config(bad, MlpOptions{}),
                    "test.json: bad.activation = \"reLU\": did you mean \"relu\"? expected one of "
                    "leaky_relu, relu, tanh");
  ConfigReader frac = doc.reader("frac");
  CHECK_THROWS_WITH(MlpOptions::from_config(frac, MlpOptions{}),
                    "test.json: frac.widths = [64.5]: expected a list of positive integers");
}
