// agent.n_step and agent.observation_normalization: the n-step sums and their discount against
// hand-computed values, the running statistics against their closed form, and both switches
// reaching the agents' updates and exported policies.
#include <torch/script.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "agent_test_support.h"
#include "algorithms/common/n_step_buffer.h"
#include "algorithms/common/observation_normalizer.h"
#include "algorithms/sac/sac_autograd.h"
#include "algorithms/td3/td3_agent.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

struct Stored {
  float observation, next_observation, done;
  double reward, cost;
};

// Steps of a 1-D chain s_i -> s_{i+1} with reward i + 1 and cost 10 (i + 1).
NStepBuffer::Step chain_step(int i, bool done = false, bool ends = false) {
  return {{static_cast<float>(i)},
          {0.5f},
          {static_cast<float>(i + 1)},
          static_cast<double>(i + 1),
          10.0 * (i + 1),
          done,
          ends};
}

}  // namespace

TEST_CASE("n-step: discounted sums over n steps, shorter horizons where the chain ends") {
  const double g = 0.9;
  NStepBuffer buffer(3, g);
  std::vector<Stored> out;
  const NStepBuffer::Sink sink = [&](const float* s, const float*, double r, double c,
                                     const float* next, float d) {
    out.push_back({s[0], next[0], d, r, c});
  };
  for (int i = 0; i < 4; ++i) buffer.add(chain_step(i), sink);
  REQUIRE(out.size() == 2);
  CHECK(out[0].observation == 0);
  CHECK(out[0].next_observation == 3);
  CHECK(out[0].reward == Approx(1 + g * 2 + g * g * 3));
  CHECK(out[0].cost == Approx(10 * (1 + g * 2 + g * g * 3)));
  // γ (1 - d) = γ³: the one-step target bootstraps with the three-step discount.
  CHECK(g * (1 - out[0].done) == Approx(g * g * g));
  // The time limit at step 4 flushes steps 2, 3, 4 with horizons 3, 2, 1, bootstrapping.
  buffer.add(chain_step(4, false, true), sink);
  REQUIRE(out.size() == 5);
  CHECK(out[2].reward == Approx(3 + g * 4 + g * g * 5));
  CHECK(out[3].reward == Approx(4 + g * 5));
  CHECK(g * (1 - out[3].done) == Approx(g * g));
  CHECK(out[4].reward == Approx(5));
  CHECK(out[4].done == 0.0f);
  CHECK(buffer.pending() == 0);

  // A termination: no bootstrap whatever the horizon.
  out.clear();
  buffer.add(chain_step(10), sink);
  buffer.add(chain_step(11, true), sink);
  REQUIRE(out.size() == 2);
  CHECK(out[0].done == 1.0f);
  CHECK(out[1].done == 1.0f);
  // A step that does not start where the last one ended flushes the chain before it.
  out.clear();
  buffer.add(chain_step(20), sink);
  buffer.add(chain_step(30), sink);
  REQUIRE(out.size() == 1);
  CHECK(out[0].observation == 20);
  CHECK(out[0].next_observation == 21);
}

TEST_CASE("observation normalisation: the running mean and population std, clipped at 10") {
  ObservationNormalizer normalizer(2);
  const std::vector<std::vector<float>> xs = {{1, 10}, {2, 10}, {3, 10}, {6, 10}};
  for (const auto& x : xs) normalizer.add(x.data());
  const double mean = 3.0, variance = (4 + 1 + 0 + 9) / 4.0;
  CHECK(normalizer.mean()[0].item<double>() == Approx(mean));
  CHECK(normalizer.scale()[0].item<double>() == Approx(std::sqrt(variance + 1e-8)));
  float out[2];
  const float x[2] = {5.0f, 11.0f};
  normalizer.normalise(x, out);
  CHECK(out[0] == Approx((5.0 - mean) / std::sqrt(variance)));
  CHECK(out[1] == 10.0f);  // (11 - 10) / 1e-4, clipped
}

TEST_CASE("observation_normalization reaches the update and is folded into the export") {
  const AgentSpec spec{4, 1, 5};
  const std::string base = small_agent_json("sac");
  auto plain =
      make_typed_agent<SacAutogradAgent>(patched(base, R"({"backend": "autograd"})"), spec);
  auto normalised = make_typed_agent<SacAutogradAgent>(
      patched(base, R"({"observation_normalization": "running"})"), spec);
  REQUIRE(plain);
  REQUIRE(normalised);
  // Observations far from N(0, 1): the normalised agent's networks see other inputs.
  const auto shifted_transitions = [&](Agent& agent) {
    auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
    float action = 0.1f;
    for (int i = 0; i < 64; ++i) {
      const torch::Tensor obs = 50.0 + 5.0 * torch::randn({4}, gen);
      const torch::Tensor next = 50.0 + 5.0 * torch::randn({4}, gen);
      agent.observe(
          {obs.data_ptr<float>(), &action, -1.0, 1.0, next.data_ptr<float>(), false, false, true});
    }
  };
  shifted_transitions(*plain);
  shifted_transitions(*normalised);
  CHECK(plain->update().at("critic_loss") != normalised->update().at("critic_loss"));

  TempDir dir;
  normalised->export_policy(dir.file("policy.pt"));
  torch::jit::Module policy = torch::jit::load(dir.file("policy.pt"));
  const std::vector<float> obs = {52.0f, 47.0f, 50.0f, 55.0f};
  float expected = 0;
  normalised->act(obs.data(), true, &expected);
  const torch::Tensor exported = policy.forward({torch::tensor(obs).reshape({1, 4})}).toTensor();
  CHECK(exported.item<float>() == Approx(expected).margin(1e-6));
}

TEST_CASE("n_step reaches the replay buffer of every off-policy agent, and not the fused update") {
  const AgentSpec spec{4, 1, 6};
  for (const std::string type : {"lac", "sac", "td3"}) {
    INFO(type);
    auto agent = make_agent_from_json(patched(small_agent_json(type), R"({"n_step": 3})"), spec);
    // 40 steps of one chain x_0 -> x_1 -> ... -> x_40.
    const torch::Tensor states = torch::randn({41, 4});
    float action = 0.2f;
    for (int i = 0; i < 40; ++i) {
      agent->observe({states[i].data_ptr<float>(), &action, -1.0, 1.0,
                      states[i + 1].data_ptr<float>(), false, false, true});
    }
    auto* off_policy = dynamic_cast<OffPolicyAgent*>(agent.get());
    REQUIRE(off_policy);
    CHECK(off_policy->replay().size() == 38);  // the last two wait for their third step
    CHECK(agent->backend() == "autograd");
  }
  CHECK_THAT(input_error_of([&] {
               make_agent_from_json(
                   patched(small_agent_json("lac"), R"({"n_step": 3, "backend": "fused"})"), spec);
             }),
             Catch::Contains("agent.n_step"));
  CHECK_THAT(input_error_of([&] {
               make_agent_from_json(patched(small_agent_json("sac"), R"({"n_step": 0})"), spec);
             }),
             Catch::Contains("agent.n_step"));
  CHECK_THAT(input_error_of([&] { make_agent_from_json(R"({"type": "ppo", "n_step": 3})", spec); }),
             Catch::Contains("agent.n_step"));
}
