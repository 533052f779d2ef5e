// The fused LAC and SAC updates (flat parameter buffers with fused Adam and Polyak, frozen
// critics, LAC's one actor pass on [s; s'] and no graph for sg(L(s, a)), hand-written passes)
// against the product's autograd ones (LacAutogradAgent, SacAutogradAgent: torch modules,
// torch::optim::Adam, per-tensor Polyak). Built from the same config and seed and fed the same
// transitions, each pair must follow the same trajectory over 100 updates.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/lac/lac_agent.h"
#include "algorithms/lac/lac_autograd.h"
#include "algorithms/sac/sac_agent.h"
#include "algorithms/sac/sac_autograd.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{6, 1, 7};
constexpr double kTolerance = 1e-5;

// The two updates of one agent block, each fed the same 300 transitions.
template <class Fused, class Autograd>
struct AgentPair {
  std::unique_ptr<Fused> fused;
  std::unique_ptr<Autograd> autograd;

  AgentPair(const std::string& agent_json, uint64_t transitions_seed)
      : fused(make_typed_agent<Fused>(patched(agent_json, R"({"backend": "fused"})"), kSpec)),
        autograd(
            make_typed_agent<Autograd>(patched(agent_json, R"({"backend": "autograd"})"), kSpec)) {
    REQUIRE(fused != nullptr);
    REQUIRE(autograd != nullptr);
    observe_random_transitions(*fused, kSpec, 300, transitions_seed);
    observe_random_transitions(*autograd, kSpec, 300, transitions_seed);
  }
};

// Every statistic of the autograd update equals the fused one's, to float rounding.
void check_same_stats(const UpdateStats& fused, const UpdateStats& autograd, int step) {
  CHECK(fused.size() == autograd.size());
  for (const auto& [name, value] : autograd) {
    INFO("update " << step << ": " << name);
    CHECK(fused.at(name) == Approx(value).epsilon(kTolerance).margin(1e-7));
  }
}

// With 300 transitions observed of 600 decay steps, the learning rates are at half their start:
// the decay is compared too.
constexpr const char* kDecay = R"({"lr_decay_steps": 600})";

}  // namespace

TEST_CASE("the fused LAC update follows the autograd one for 100 updates") {
  // λ starts below its clip at 1, so that its steps are compared too.
  AgentPair<LacAgent, LacAutogradAgent> pair(
      patched(patched(small_agent_json("lac"), kDecay), R"({"lambda": 0.5})"), 3);
  LacAgent& fused = *pair.fused;
  LacAutogradAgent& autograd = *pair.autograd;
  CHECK(fused.backend() == "fused");
  CHECK(autograd.backend() == "autograd");
  const auto actor_start = snapshot(*fused.actor());
  REQUIRE(max_parameter_difference(*fused.actor(), *autograd.actor()) == 0.0);
  REQUIRE(max_parameter_difference(*fused.critic(), *autograd.critic()) == 0.0);

  for (int step = 0; step < 100; ++step) check_same_stats(fused.update(), autograd.update(), step);
  CHECK(changed_tensors(actor_start, *fused.actor()) == actor_start.size());  // it did learn
  CHECK(fused.lambda() > 0.501);
  CHECK(max_parameter_difference(*fused.actor(), *autograd.actor()) < kTolerance);
  CHECK(max_parameter_difference(*fused.critic(), *autograd.critic()) < kTolerance);
  CHECK(max_parameter_difference(*fused.target_actor(), *autograd.target_actor()) < kTolerance);
  CHECK(max_parameter_difference(*fused.target_critic(), *autograd.target_critic()) < kTolerance);
  CHECK(fused.lambda() == Approx(autograd.lambda()).epsilon(kTolerance));
  CHECK(fused.entropy_weight() == Approx(autograd.entropy_weight()).epsilon(kTolerance));
}

TEST_CASE("the fused SAC update follows the autograd one for 100 updates") {
  AgentPair<SacAgent, SacAutogradAgent> pair(patched(small_agent_json("sac"), kDecay), 4);
  SacAgent& fused = *pair.fused;
  SacAutogradAgent& autograd = *pair.autograd;
  const auto actor_start = snapshot(*fused.actor());
  const double entropy_weight_start = fused.entropy_weight();
  REQUIRE(max_parameter_difference(*fused.actor(), *autograd.actor()) == 0.0);
  REQUIRE(max_parameter_difference(*fused.critic(), *autograd.critic()) == 0.0);

  for (int step = 0; step < 100; ++step) check_same_stats(fused.update(), autograd.update(), step);
  CHECK(changed_tensors(actor_start, *fused.actor()) == actor_start.size());  // it did learn
  CHECK(fused.entropy_weight() != entropy_weight_start);
  CHECK(max_parameter_difference(*fused.actor(), *autograd.actor()) < kTolerance);
  CHECK(max_parameter_difference(*fused.critic(), *autograd.critic()) < kTolerance);
  CHECK(max_parameter_difference(*fused.target_critic(), *autograd.target_critic()) < kTolerance);
  CHECK(fused.entropy_weight() == Approx(autograd.entropy_weight()).epsilon(kTolerance));
}
