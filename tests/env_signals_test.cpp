// An env must report the signals guidedrl's outputs read by name (core/env.h required_signals()):
// one that lacks one is rejected when it is built, naming the signal, not read out of bounds
// later by the metrics or the time series.
#include <catch2/catch.hpp>

#include "core/env.h"
#include "core/error.h"
#include "experiments/env_setup.h"

using namespace guidedrl;

namespace {

// A one-state env that reports every required signal but the RL part of the force.
class NoRlForceEnv : public Env {
 public:
  NoRlForceEnv() {
    for (const auto& name : required_signals()) {
      if (name != "force_rl") names_.push_back(name);
    }
    signals_.assign(names_.size(), 0.0);
    step_.observation = observation_;
    step_.info.signals = signals_;
  }
  const std::vector<float>& reset(std::optional<uint64_t>) override { return observation_; }
  const Step& step(const float*) override { return step_; }
  int observation_dim() const override { return 1; }
  int action_dim() const override { return 1; }
  int max_episode_steps() const override { return 1; }
  const std::vector<std::string>& signal_names() const override { return names_; }
  const std::vector<double>& reset_signals() const override { return signals_; }
  const std::vector<double>& state() const override { return signals_; }
  PriorContext prior_context() const override { return {}; }

 private:
  std::vector<std::string> names_;
  std::vector<double> signals_;
  std::vector<float> observation_{0.0f};
  Step step_;
};

std::unique_ptr<Env> create_env(ConfigReader& block, const PriorFactory&) {
  block.done();
  return std::make_unique<NoRlForceEnv>();
}

GUIDEDRL_REGISTER(EnvRegistry, "no_rl_force", create_env);

}  // namespace

TEST_CASE("an env without a signal the outputs read is rejected when built, naming it") {
  const auto origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"config.json", "."});
  try {
    build_controlled_env(Json{{"type", "no_rl_force"}}, Json{{"type", "zero"}}, origin);
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("config.json: env.type = \"no_rl_force\"") != std::string::npos);
    CHECK(what.find("no signal \"force_rl\"") != std::string::npos);
  }
}

TEST_CASE("signal_index finds a signal, and names the place and the signals there otherwise") {
  const std::vector<std::string> names = {"time", "x"};
  CHECK(signal_index(names, "x", "metrics") == 1);
  try {
    signal_index(names, "v", "metrics");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == "metrics: the env has no signal \"v\"; it has: time, x");
  }
}
