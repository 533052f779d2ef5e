#include "policies/networks/single_observation_actor.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"

using namespace guidedrl;

TEST_CASE("the single-observation path gives the batched actor's heads") {
  at::set_num_threads(1);
  for (Activation activation : {Activation::kLeakyRelu, Activation::kRelu, Activation::kTanh}) {
    SquashedGaussianOptions options;
    options.network = {{64, 32}, activation};
    options.log_std_min = -2.0;
    options.log_std_max = 0.1;
    SquashedGaussianActor actor(7, 3, options);
    auto gen = at::make_generator<at::CPUGeneratorImpl>(5);
    actor->network()->initialize(Initialization::kTorchDefault, gen);
    SingleObservationActor single(*actor);

    const torch::Tensor obs = 3.0 * torch::randn({50, 7});
    torch::NoGradGuard no_grad;
    const auto [mean, log_std] = actor->distribution(obs);
    float m[3], s[3];
    double worst = 0.0;
    for (int i = 0; i < 50; ++i) {
      const torch::Tensor row = obs[i].contiguous();
      single.heads(row.data_ptr<float>(), m, s);
      for (int j = 0; j < 3; ++j) {
        worst = std::max(worst, std::abs(m[j] - mean[i][j].item<double>()));
        worst = std::max(worst, std::abs(s[j] - log_std[i][j].item<double>()));
      }
    }
    CHECK(worst <= 1e-5);
    // Some log-stds were clamped, so the clamp is exercised.
    CHECK(log_std.max().item<double>() == Approx(0.1));
  }
}
