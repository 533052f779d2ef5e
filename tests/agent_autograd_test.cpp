// The autograd LAC and SAC agents: agent.backend, each ablation switch (the loss it names, computed
// here independently from the agent's networks), checkpoints with torch::optim::Adam's state, and
// `guidedrl run` on the autograd backend.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/lac/lac_autograd.h"
#include "algorithms/sac/sac_autograd.h"
#include "core/error.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;
using Catch::Matchers::Contains;

namespace {

const AgentSpec kSpec{6, 1, 11};
constexpr int64_t kBatch = 32;  // small_agent_json's batch size

// An autograd agent of `type` with `patch`, fed 200 transitions.
template <class AgentType>
std::unique_ptr<AgentType> autograd_agent(const std::string& type, const std::string& patch) {
  const std::string autograd = patched(small_agent_json(type), R"({"backend": "autograd"})");
  auto agent = make_typed_agent<AgentType>(patched(autograd, patch), kSpec);
  REQUIRE(agent != nullptr);
  observe_random_transitions(*agent, kSpec, 200, 5);
  return agent;
}

// A batch of random transitions, done on about a fifth of the rows.
ReplayBatch random_batch(uint64_t seed) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  ReplayBatch b;
  b.observation = torch::randn({kBatch, kSpec.observation_dim}, gen);
  b.action = torch::rand({kBatch, kSpec.action_dim}, gen) * 2.0 - 1.0;
  b.reward = torch::randn({kBatch}, gen);
  b.cost = b.reward.abs();
  b.next_observation = torch::randn({kBatch, kSpec.observation_dim}, gen);
  b.done = (torch::rand({kBatch}, gen) < 0.2).to(torch::kFloat);
  return b;
}

torch::Tensor random_noise(int64_t rows, uint64_t seed) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  return torch::randn({rows, kSpec.action_dim}, gen);
}

// The raw output of a network on [s, a].
torch::Tensor network_output(Mlp& network, const torch::Tensor& s, const torch::Tensor& a) {
  return network->forward(torch::cat({s, a}, -1));
}

bool same(const torch::Tensor& a, const torch::Tensor& b) {
  return torch::allclose(a, b, 1e-5, 1e-6);
}

// The LAC target c̃ + γ (1 - d) L(s', a'') for a given L(s', a'').
torch::Tensor lac_target(const LacAutogradAgent& agent, const ReplayBatch& b,
                         const torch::Tensor& next_lyapunov, double cost_scale) {
  return cost_scale * b.cost + agent.options().gamma * (1.0 - b.done) * next_lyapunov;
}

}  // namespace

TEST_CASE("agent.backend: auto picks autograd for a switch the fused update does not implement") {
  const auto lac = make_agent_from_json(small_agent_json("lac"), kSpec);
  CHECK(lac->backend() == "fused");
  CHECK(make_agent_from_json(patched(small_agent_json("lac"), R"({"backend": "autograd"})"), kSpec)
            ->backend() == "autograd");
  for (const char* patch :
       {R"({"lyapunov_output": "scalar"})", R"({"actor_entropy": false})",
        R"({"learn_lambda": false})", R"({"target_action": "actor"})", R"({"cost_scale": 2})"}) {
    INFO(patch);
    const auto agent = make_agent_from_json(patched(small_agent_json("lac"), patch), kSpec);
    CHECK(dynamic_cast<LacAutogradAgent*>(agent.get()) != nullptr);
  }
  for (const char* patch : {R"({"twin_critics": false})", R"({"cost_scale": 0.5})"}) {
    INFO(patch);
    const auto agent = make_agent_from_json(patched(small_agent_json("sac"), patch), kSpec);
    CHECK(dynamic_cast<SacAutogradAgent*>(agent.get()) != nullptr);
  }
  CHECK(make_agent_from_json(small_agent_json("sac"), kSpec)->backend() == "fused");
  CHECK_THAT(input_error_of([] {
               make_agent_from_json(patched(small_agent_json("sac"),
                                            R"({"backend": "fused", "twin_critics": false})"),
                                    kSpec);
             }),
             Contains("agent.twin_critics = false: not implemented by the fused update"));
}

TEST_CASE("the paper's LQR-guided config runs LAC's fused update under agent.backend auto") {
  const Json paper =
      read_json(std::string(GUIDEDRL_SOURCE_DIR) + "/experiments/configs/paper/lqr_guided.json");
  REQUIRE_FALSE(paper["agent"].contains("backend"));
  CHECK(make_agent_from_json(paper["agent"].dump(), {16, 1, 0})->backend() == "fused");
}

TEST_CASE("lyapunov_output: L is the critic's width-1 output, or its softplus") {
  const ReplayBatch b = random_batch(1);
  const torch::Tensor noise = random_noise(kBatch, 2);
  for (const std::string output : {"scalar", "softplus", "sum_of_squares"}) {
    INFO(output);
    auto agent =
        autograd_agent<LacAutogradAgent>("lac", R"({"lyapunov_output": ")" + output + "\"}");
    torch::NoGradGuard no_grad;
    const torch::Tensor next_action =
        agent->target_actor()->sample(b.next_observation, noise).action;
    const torch::Tensor z =
        network_output(agent->target_critic()->network(), b.next_observation, next_action);
    REQUIRE(z.size(1) == (output == "sum_of_squares" ? 32 : 1));
    const torch::Tensor lyapunov = output == "scalar"     ? z.squeeze(-1)
                                   : output == "softplus" ? torch::softplus(z.squeeze(-1))
                                                          : z.square().sum(-1);
    CHECK(same(agent->critic_target(b, noise), lac_target(*agent, b, lyapunov, 1.0)));
  }
}

TEST_CASE("target_action actor: the critic target's a'' comes from the current actor") {
  auto agent = autograd_agent<LacAutogradAgent>("lac", R"({"target_action": "actor"})");
  for (int i = 0; i < 3; ++i) agent->update();  // the actor moves away from its target
  REQUIRE(max_parameter_difference(*agent->actor(), *agent->target_actor()) > 1e-4);
  const ReplayBatch b = random_batch(3);
  const torch::Tensor noise = random_noise(kBatch, 4);
  torch::NoGradGuard no_grad;
  const auto next_lyapunov = [&](SquashedGaussianActor& actor) {
    return agent->target_critic()->forward(b.next_observation,
                                           actor->sample(b.next_observation, noise).action);
  };
  const torch::Tensor target = agent->critic_target(b, noise);
  CHECK(same(target, lac_target(*agent, b, next_lyapunov(agent->actor()), 1.0)));
  CHECK_FALSE(same(target, lac_target(*agent, b, next_lyapunov(agent->target_actor()), 1.0)));
}

TEST_CASE("cost_scale multiplies LAC's cost in the critic target and the Lyapunov decrease") {
  auto agent = autograd_agent<LacAutogradAgent>("lac", R"({"cost_scale": 3})");
  const ReplayBatch b = random_batch(5);
  const torch::Tensor noise = random_noise(2 * kBatch, 6);
  const auto loss = agent->actor_loss(b, noise);
  torch::NoGradGuard no_grad;
  const torch::Tensor next_lyapunov = agent->target_critic()->forward(
      b.next_observation,
      agent->target_actor()->sample(b.next_observation, noise.narrow(0, 0, kBatch)).action);
  CHECK(same(agent->critic_target(b, noise.narrow(0, 0, kBatch)),
             lac_target(*agent, b, next_lyapunov, 3.0)));
  const torch::Tensor next_action =
      agent->actor()->sample(b.next_observation, noise.narrow(0, kBatch, kBatch)).action;
  const double delta = (agent->critic()->forward(b.next_observation, next_action) -
                        agent->critic()->forward(b.observation, b.action) +
                        agent->lac_options().alpha3 * 3.0 * b.cost)
                           .mean()
                           .item<double>();
  CHECK(loss.lyapunov_decrease.item<double>() == Approx(delta).epsilon(1e-5));
}

TEST_CASE("actor_entropy false: J_π = λ Δ, and the entropy weight is neither used nor learned") {
  const ReplayBatch b = random_batch(7);
  const torch::Tensor noise = random_noise(2 * kBatch, 8);
  for (const bool entropy : {false, true}) {
    INFO("actor_entropy " << entropy);
    auto agent = autograd_agent<LacAutogradAgent>(
        "lac", std::string(R"({"actor_entropy": )") + (entropy ? "true" : "false") + "}");
    const auto loss = agent->actor_loss(b, noise);
    const double log_prob = agent->actor()
                                ->sample(b.observation, noise.narrow(0, 0, kBatch))
                                .log_prob.mean()
                                .item<double>();
    const double expected = agent->lambda() * loss.lyapunov_decrease.item<double>() +
                            (entropy ? agent->entropy_weight() * log_prob : 0.0);
    CHECK(loss.loss.item<double>() == Approx(expected).epsilon(1e-5));
    const double weight = agent->entropy_weight();
    const UpdateStats stats = agent->update();
    CHECK((agent->entropy_weight() == weight) == !entropy);
    CHECK(stats.count("entropy_weight") == (entropy ? 1 : 0));
  }
}

TEST_CASE("learn_lambda false: λ stays at agent.lambda") {
  for (const bool learn : {false, true}) {
    INFO("learn_lambda " << learn);
    auto agent =
        autograd_agent<LacAutogradAgent>("lac", std::string(R"({"lambda": 0.5, "learn_lambda": )") +
                                                    (learn ? "true" : "false") + "}");
    const double initial = agent->lambda();
    CHECK(initial == Approx(0.5));
    for (int i = 0; i < 5; ++i) CHECK(agent->update().count("lambda_loss") == (learn ? 1 : 0));
    CHECK((agent->lambda() == initial) == !learn);
  }
}

TEST_CASE("twin_critics false: one Q network in SAC's target and critic loss, no min") {
  const ReplayBatch b = random_batch(9);
  const torch::Tensor noise = random_noise(kBatch, 10);
  for (const bool twin : {false, true}) {
    INFO("twin_critics " << twin);
    auto agent = autograd_agent<SacAutogradAgent>(
        "sac",
        std::string(R"({"cost_scale": 2, "twin_critics": )") + (twin ? "true" : "false") + "}");
    const torch::Tensor target = agent->critic_target(b, noise);
    const torch::Tensor loss = agent->critic_loss(b, target);
    torch::NoGradGuard no_grad;
    const auto next = agent->actor()->sample(b.next_observation, noise);
    const torch::Tensor q1 =
        network_output(agent->target_critic()->q1(), b.next_observation, next.action).squeeze(-1);
    const torch::Tensor q2 =
        network_output(agent->target_critic()->q2(), b.next_observation, next.action).squeeze(-1);
    const torch::Tensor next_q = twin ? torch::min(q1, q2) : q1;
    const torch::Tensor expected_target =
        2.0 * b.reward + agent->options().gamma * (1.0 - b.done) *
                             (next_q - agent->entropy_weight() * next.log_prob);
    CHECK(same(target, expected_target));
    const auto squared_error = [&](Mlp& q) {
      return (network_output(q, b.observation, b.action).squeeze(-1) - expected_target)
          .square()
          .mean();
    };
    torch::Tensor expected_loss = squared_error(agent->critic()->q1());
    if (twin) expected_loss = expected_loss + squared_error(agent->critic()->q2());
    CHECK(loss.item<double>() == Approx(expected_loss.item<double>()).epsilon(1e-5));
  }
}

TEST_CASE("an autograd agent's checkpoint continues its training exactly, Adam's state included") {
  for (const std::string type : {"lac", "sac"}) {
    INFO(type);
    const TempDir dir;
    const std::string json = patched(small_agent_json(type), R"({"backend": "autograd"})");
    auto trained = make_agent_from_json(json, kSpec);
    observe_random_transitions(*trained, kSpec, 200, 12);
    for (int i = 0; i < 5; ++i) trained->update();
    trained->save(dir.path());
    auto restored = make_agent_from_json(json, kSpec);
    restored->load(dir.path());
    for (int i = 0; i < 5; ++i) CHECK(restored->update() == trained->update());
  }
}

TEST_CASE("guidedrl run trains and resumes LAC and SAC on agent.backend autograd") {
  for (const std::string type : {"lac", "sac"}) {
    INFO(type);
    TempDir dir;
    Json config = tiny_config(2);
    config["agent"]["type"] = type;
    config["agent"]["backend"] = "autograd";
    config["train"]["checkpoint_every"] = 1;
    write_text(dir.file("config.json"), config.dump());
    const std::string run = dir.file("run");
    const std::string command = "run " + dir.file("config.json") + " --out " + run;
    const CommandResult first = run_guidedrl(command);
    INFO(first.err);
    REQUIRE(first.status == 0);
    CHECK(read_json(run + "/summary.json")["agent_backend"] == "autograd");
    CHECK_THAT(read_text(run + "/log.txt"), Contains("agent backend autograd"));
    CHECK(read_json(run + "/config.json")["agent"]["backend"] == "autograd");
    // As if stopped after its last checkpoint: --resume loads it and tests the best one.
    Json summary = read_json(run + "/summary.json");
    summary["status"] = "interrupted";
    write_text(run + "/summary.json", summary.dump());
    const CommandResult resumed = run_guidedrl(command + " --resume");
    INFO(resumed.err);
    CHECK(resumed.status == 0);
    CHECK(read_json(run + "/summary.json")["status"] == "ok");
  }
}

TEST_CASE("guidedrl run: agent.backend auto with a switch runs autograd, fused refuses it") {
  TempDir dir;
  Json config = tiny_config(1);
  config["agent"]["learn_lambda"] = false;
  write_text(dir.file("auto.json"), config.dump());
  const CommandResult ran =
      run_guidedrl("run " + dir.file("auto.json") + " --out " + dir.file("a"));
  INFO(ran.err);
  REQUIRE(ran.status == 0);
  CHECK(read_json(dir.file("a/summary.json"))["agent_backend"] == "autograd");
  CHECK(read_json(dir.file("a/config.json"))["agent"]["backend"] == "auto");

  config["agent"]["backend"] = "fused";
  write_text(dir.file("fused.json"), config.dump());
  const CommandResult fused =
      run_guidedrl("run " + dir.file("fused.json") + " --out " + dir.file("f"));
  CHECK(fused.status == 2);
  CHECK(line_count(fused.err) == 1);
  CHECK_THAT(fused.err, Contains("agent.learn_lambda = false: not implemented by the fused update "
                                 "(agent.backend = \"fused\")"));

  config["agent"]["backend"] = "gpu";
  write_text(dir.file("bad.json"), config.dump());
  const CommandResult bad = run_guidedrl("run " + dir.file("bad.json") + " --out " + dir.file("b"));
  CHECK(bad.status == 2);
  CHECK(line_count(bad.err) == 1);
  CHECK_THAT(bad.err, Contains("agent.backend = \"gpu\"") &&
                          Contains("expected one of auto, autograd, fused"));
}

TEST_CASE("bench update times the autograd update, with FLOPs null where it does not count them") {
  const CommandResult r = run_guidedrl(
      "bench update --agent lac --updates 2 --warmup 0 --set agent.backend=autograd "
      "--set agent.batch_size=16 --set 'agent.actor.widths=[16,16]' "
      "--set 'agent.critic.widths=[16,16]'");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Json report = Json::parse(r.out);
  CHECK(report["backend"] == "autograd");
  CHECK(report["gflop_per_update"].is_null());
  CHECK(report["efficiency"].is_null());
  CHECK(report["update_ms"].get<double>() > 0);
}
