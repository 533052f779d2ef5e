#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "agent_test_support.h"
#include "core/error.h"
#include "policies/networks/squashed_gaussian_actor.h"

using namespace guidedrl;

TEST_CASE("the stable log-det equals log(1 - tanh²u) in fp64 for |u| <= 8") {
  const torch::Tensor u = torch::linspace(-8.0, 8.0, 16001, torch::kFloat64);
  const torch::Tensor naive = torch::log(1.0 - torch::tanh(u).square());
  CHECK((tanh_log_det(u) - naive).abs().max().item<double>() <= 1e-6);
}

TEST_CASE("the log-det has the reference values and stays finite in fp32") {
  const std::vector<double> u = {0.0, 1.0, -1.0, 5.0, -5.0, 20.0, -20.0};
  const std::vector<double> expected = {0.0,         -0.86756166,  -0.86756166, -8.61379644,
                                        -8.61379644, -38.61370564, -38.61370564};
  const torch::Tensor in64 = torch::tensor(u, torch::kFloat64);
  const torch::Tensor out64 = tanh_log_det(in64);
  const torch::Tensor out32 = tanh_log_det(in64.to(torch::kFloat32));
  for (size_t i = 0; i < u.size(); ++i) {
    CHECK(out64[i].item<double>() == Approx(expected[i]).margin(1e-8));
    CHECK(out32[i].item<double>() == Approx(expected[i]).margin(1e-4));
  }
  // The naive form saturates to log(0) in fp32 already at |u| = 20.
  CHECK(std::isinf(torch::log(1.0 - torch::tanh(torch::tensor({20.0f})).square()).item<float>()));
  CHECK(std::isfinite(tanh_log_det(torch::tensor({100.0f})).item<float>()));
}

TEST_CASE("the squashed density integrates to 1 over (-1, 1)") {
  for (const auto& [mean, log_std] :
       std::vector<std::pair<double, double>>{{0.3, -0.5}, {0.0, 0.0}, {-1.2, -1.5}}) {
    // Trapezoid rule in a on (-1, 1); the density vanishes at both ends.
    const int n = 200001;
    const torch::Tensor a = torch::linspace(-1.0, 1.0, n, torch::kFloat64).narrow(0, 1, n - 2);
    const torch::Tensor u = torch::atanh(a).unsqueeze(-1);
    const torch::Tensor density = torch::exp(
        squashed_gaussian_log_prob(u, torch::full_like(u, mean), torch::full_like(u, log_std)));
    const double h = 2.0 / (n - 1);
    const double integral = h * density.sum().item<double>();
    INFO("mean " << mean << ", log std " << log_std);
    CHECK(integral == Approx(1.0).margin(1e-3));
  }
}

TEST_CASE("the log-probability sums log N(u, μ, σ) - log(1 - tanh²u) over the action") {
  const torch::Tensor u = torch::tensor({{0.4, -2.0}}, torch::kFloat64);
  const torch::Tensor mean = torch::tensor({{0.1, -1.0}}, torch::kFloat64);
  const torch::Tensor log_std = torch::tensor({{-0.3, 0.2}}, torch::kFloat64);
  double expected = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double x = u[0][i].item<double>(), m = mean[0][i].item<double>();
    const double s = std::exp(log_std[0][i].item<double>());
    expected += -0.5 * std::pow((x - m) / s, 2) - std::log(s) - 0.5 * std::log(2 * M_PI) -
                std::log(1 - std::pow(std::tanh(x), 2));
  }
  CHECK(squashed_gaussian_log_prob(u, mean, log_std).item<double>() == Approx(expected));
}

TEST_CASE("the actor samples tanh(μ + σε), acts tanh(μ) and clamps the log-std") {
  SquashedGaussianOptions options;
  options.network = {{16}, Activation::kLeakyRelu};
  options.log_std_min = -5.0;
  options.log_std_max = 0.5;
  SquashedGaussianActor actor(3, 2, options);
  const torch::Tensor obs = torch::randn({5, 3});
  const auto [mean, log_std] = actor->distribution(obs);
  CHECK(mean.sizes() == torch::IntArrayRef({5, 2}));
  CHECK(torch::allclose(actor->deterministic(obs), torch::tanh(mean)));

  const torch::Tensor noise = torch::randn({5, 2});
  const auto sample = actor->sample(obs, noise);
  const torch::Tensor u = mean + log_std.exp() * noise;
  CHECK(torch::allclose(sample.action, torch::tanh(u)));
  CHECK(torch::allclose(sample.log_prob, squashed_gaussian_log_prob(u, mean, log_std)));
  CHECK(sample.log_prob.sizes() == torch::IntArrayRef({5}));

  torch::NoGradGuard no_grad;
  auto& head = actor->network()->layers().back();
  head->bias.narrow(0, 2, 2).fill_(100.0);
  CHECK(actor->distribution(obs).second.max().item<double>() == 0.5);
  head->bias.narrow(0, 2, 2).fill_(-100.0);
  CHECK(actor->distribution(obs).second.min().item<double>() == -5.0);
}

TEST_CASE("an actor block rejects a log-std range that is empty") {
  auto doc = guidedrl::testing::json_document(R"({"actor": {"log_std_min": 1, "log_std_max": 1}})");
  ConfigReader block = doc.reader("actor");
  CHECK_THROWS_WITH(SquashedGaussianOptions::from_config(block, SquashedGaussianOptions{}),
                    "test.json: actor.log_std_max = 1: expected a number > actor.log_std_min = 1");
}
