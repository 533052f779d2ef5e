// The safety shield (`safety` block): the supervisor's trigger, release and hold, the one-step
// prediction, the RL authority limits, and training with a scripted actor that drives the
// structure towards the limit.
#include "policies/safety/safety_shield.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/agent.h"
#include "experiments/trainer.h"
#include "policies/control/lqr_prior.h"
#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

// force = -gain * x (the supervisor's fallback or a guiding prior in these tests).
class ProportionalPrior : public Prior {
 public:
  explicit ProportionalPrior(double gain) : gain_(gain) {}
  void act(const double* state, double* force) const override { force[0] = -gain_ * state[0]; }
  double alpha() const override { return 1.0; }

 private:
  double gain_;
};

const std::vector<std::string> kSignals = {"x", "v", "abs_acc", "ground_acc"};

std::vector<double> signals(double x, double abs_acc) { return {x, 0.0, abs_acc, 0.0}; }

// The env's state [x, v] (Env::state()), which the priors and the prediction act on.
std::vector<double> state(double x, double v = 0.0) { return {x, v}; }

SafetyOptions options_from(Json block) {
  ConfigReader reader(&block, "safety", std::make_shared<ConfigOrigin>());
  return SafetyOptions::from_config(reader);
}

SafetyShield make_shield(const Json& block, const Prior* guiding = nullptr,
                         double fallback_gain = 2.0,
                         std::optional<StructureModel> model = std::nullopt) {
  SafetyShield::Plant plant;
  plant.guiding_prior = guiding;
  plant.fallback = std::make_unique<ProportionalPrior>(fallback_gain);
  plant.prediction_model = model;
  plant.signal_names = kSignals;
  plant.action_scale = 1.0;
  return SafetyShield(options_from(block), std::move(plant));
}

const Json kMeasuredSupervisor = {
    {"limit", {{"value", 10.0}}},
    {"supervisor", {{"trigger", 0.8}, {"release", 0.5}, {"hold", 3}, {"predict", false}}}};

// A scripted actor that drives the oscillator at its natural frequency (10 rad/s for k = 100,
// m = 1): the response grows every cycle until something stops it.
class ResonantPump : public Agent {
 public:
  explicit ResonantPump(double scale) : scale_(scale) {}
  void act(const float*, bool, float* action) override {
    action[0] = static_cast<float>(scale_ * std::sin(10.0 * 0.02 * calls_++));
  }
  void observe(const Transition& t) override {
    ++stored_;
    own_ += t.own_action ? 1 : 0;
  }
  int64_t stored_transitions() const override { return stored_; }
  UpdateStats update() override { return {}; }
  void save(const std::string& directory) const override {
    std::filesystem::create_directories(directory);
    write_text(directory + "/pump.txt", std::to_string(calls_));
  }
  void load(const std::string&) override {}
  void export_policy(const std::string& path) const override { write_text(path, ""); }

 private:
  double scale_;
  long calls_ = 0;
  int64_t stored_ = 0, own_ = 0;
};

GUIDEDRL_REGISTER(AgentRegistry, "test_resonant_pump",
                  [](ConfigReader& block, const AgentSpec&) -> std::unique_ptr<Agent> {
                    return std::make_unique<ResonantPump>(
                        block.number("action_scale", 1.0, Range::positive()));
                  });

// One 6 s episode of the pump on a linear plant (no cubic term), unguided, limit 3 m/s².
Json pump_config(const Json& safety) {
  Json config = tiny_config(1);
  config["env"]["steps"] = 300;
  config["env"]["cubic_stiffness"] = 0.0;
  config["prior"] = {{"type", "zero"}};
  config["agent"] = {{"type", "test_resonant_pump"}, {"action_scale", 1.0}};
  config["train"] = {{"episodes", 1}, {"learning_starts", 1000000}};
  config["safety"] = safety;
  return config;
}

const Json kPaperLqr = {
    {"type", "lqr"}, {"assumed_model", {{"mass", 1.6}, {"damping", -0.5}, {"stiffness", 181.0}}}};

// Trains in-process (the scripted agent is registered in this binary) and returns the run dir.
std::string train(const TempDir& dir, const std::string& name, const Json& config) {
  write_text(dir.file(name + ".json"), config.dump());
  Trainer trainer(load_config(dir.file(name + ".json")), dir.file(name));
  REQUIRE(trainer.run(false) == 0);
  return dir.file(name);
}

size_t first_index_above(const std::vector<double>& values, double bound) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::abs(values[i]) > bound) return i;
  }
  return values.size();
}

}  // namespace

TEST_CASE("the supervisor takes over above trigger x limit and hands back after hold calm steps") {
  ProportionalPrior guiding(1.0);
  SafetyShield shield = make_shield(kMeasuredSupervisor, &guiding, 2.0);
  shield.begin_episode(1, 0.0, signals(0.0, 0.0), state(0.0));
  CHECK(shield.episode().limit == 10.0);

  shield.observe(signals(0.1, 7.9), state(0.1));
  CHECK_FALSE(shield.supervising());
  float action[1] = {0.3f};
  CHECK(shield.shape(action));
  CHECK(action[0] == 0.3f);

  shield.observe(signals(0.1, 8.1), state(0.1));
  REQUIRE(shield.supervising());
  CHECK(shield.episode().interventions == 1);
  // The RL part makes the applied force the fallback's: -2 x, minus the guiding prior's -1 x.
  CHECK_FALSE(shield.shape(action));
  CHECK(action[0] == Approx(-2.0 * 0.1 - (-1.0 * 0.1)));

  for (double response : {4.0, 4.0, 6.0, 4.0, 4.0}) {
    shield.observe(signals(0.0, response), state(0.0));
    CHECK(shield.supervising());  // a step at 6 > release x limit restarts the hold count
  }
  shield.observe(signals(0.0, 4.0), state(0.0));
  CHECK_FALSE(shield.supervising());
  CHECK(shield.episode().steps_above_limit == 0);

  shield.observe(signals(0.0, 11.0), state(0.0));
  CHECK(shield.supervising());
  CHECK(shield.episode().interventions == 2);
  CHECK(shield.episode().steps_above_limit == 1);
  CHECK(shield.episode().peak_response == 11.0);
  CHECK(shield.episode().supervised_steps == 1);
}

TEST_CASE("the limit defaults to the uncontrolled peak and a new episode starts unsupervised") {
  SafetyShield shield = make_shield(
      {{"limit", {{"fraction_of_uncontrolled", 0.9}}}, {"supervisor", {{"predict", false}}}});
  shield.begin_episode(1, 4.0, signals(0.0, 0.0), state(0.0));
  CHECK(shield.episode().limit == Approx(3.6));
  shield.observe(signals(0.0, 3.0), state(0.0));  // > 0.8 x 3.6
  CHECK(shield.supervising());
  shield.begin_episode(2, 2.0, signals(0.0, 0.0), state(0.0));
  CHECK_FALSE(shield.supervising());
  CHECK(shield.episode().limit == Approx(1.8));
  CHECK(shield.episode().interventions == 0);
}

TEST_CASE("a displacement limit watches |x|, measured and predicted") {
  const LinearOscillator plant{1.0, 0.0, 100.0};
  SafetyShield measured = make_shield({{"limit", {{"response", "displacement"}, {"value", 0.01}}},
                                       {"supervisor", {{"predict", false}}}});
  measured.begin_episode(1, 0.0, signals(0.0, 0.0), state(0.0));
  measured.observe(signals(0.0079, 100.0), state(0.0079));  // any acceleration; 0.0079 < 0.8 x 0.01
  CHECK_FALSE(measured.supervising());
  measured.observe(signals(-0.0081, 0.0), state(-0.0081));
  CHECK(measured.supervising());
  CHECK(measured.episode().peak_response == 0.0081);

  SafetyShield predicted = make_shield(
      {{"limit", {{"response", "displacement"}, {"value", 0.01}}}, {"supervisor", Json::object()}},
      nullptr, 0.0, plant.structure());
  predicted.begin_episode(1, 0.0, signals(0.0, 0.0), state(0.0));
  predicted.observe({0.0075, 0.5, 0.0, 0.0},
                    state(0.0075, 0.5));  // moving outwards at 0.5 m/s: 0.0175 next step
  CHECK_FALSE(predicted.supervising());
  float action[1] = {0.0f};
  CHECK_FALSE(predicted.shape(action));
  CHECK(predicted.supervising());
}

TEST_CASE("the shield reads the state from Env::state(), not from the x and v signals") {
  // The signals report x = 0 (as a building's relative displacements would not be [x, v]); the
  // priors and the takeover act on the state passed beside them.
  ProportionalPrior guiding(10.0);
  SafetyShield bounded = make_shield(
      {{"authority", {{"type", "relative"}, {"kappa", 0.5}, {"epsilon", 0.05}}}}, &guiding);
  bounded.begin_episode(1, 1.0, signals(0.0, 0.0), state(0.04));
  float action[1] = {-0.4f};
  bounded.shape(action);
  CHECK(action[0] == Approx(-0.25));  // prior force -0.4 on the state: 0.5 x 0.4 + 0.05

  ProportionalPrior weak(1.0);
  SafetyShield supervised = make_shield(kMeasuredSupervisor, &weak, 2.0);
  supervised.begin_episode(1, 0.0, signals(0.0, 0.0), state(0.0));
  supervised.observe(signals(0.0, 8.1), state(0.1, -0.3));
  REQUIRE(supervised.supervising());
  CHECK_FALSE(supervised.shape(action));
  CHECK(action[0] == Approx(-2.0 * 0.1 - (-1.0 * 0.1)));
}

TEST_CASE("the authority ramp grows from start to the action scale over ramp_episodes") {
  SafetyShield shield =
      make_shield({{"authority", {{"type", "ramp"}, {"start", 0.2}, {"ramp_episodes", 4}}}});
  const std::vector<std::pair<int, double>> expected = {{1, 0.2}, {3, 0.6}, {5, 1.0}, {9, 1.0}};
  for (const auto& [episode, bound] : expected) {
    shield.begin_episode(episode, 1.0, signals(0.0, 0.0), state(0.0));
    REQUIRE(shield.episode().authority);
    CHECK(*shield.episode().authority == Approx(bound));
    float action[1] = {-0.9f};
    CHECK(shield.shape(action));
    CHECK(action[0] == Approx(-std::min(0.9, bound)));
  }
}

TEST_CASE("the relative authority bounds the RL part by kappa times the prior's force") {
  ProportionalPrior guiding(10.0);
  SafetyShield shield = make_shield(
      {{"authority", {{"type", "relative"}, {"kappa", 0.5}, {"epsilon", 0.05}}}}, &guiding);
  shield.begin_episode(1, 1.0, signals(0.0, 0.0), state(0.0));
  float action[1] = {0.4f};
  shield.shape(action);
  CHECK(action[0] == Approx(0.05));  // at rest the prior's force is 0: only epsilon is left
  shield.observe(signals(0.04, 0.0),
                 state(0.04));  // prior force -0.4: bound 0.5 x 0.4 + 0.05 = 0.25
  action[0] = -0.4f;
  shield.shape(action);
  CHECK(action[0] == Approx(-0.25));
}

TEST_CASE("the prediction takes over before an action that would cross the trigger") {
  const LinearOscillator plant{1.0, 0.0, 100.0};
  SafetyShield shield =
      make_shield({{"limit", {{"value", 10.0}}}, {"supervisor", {{"trigger", 0.8}}}}, nullptr, 0.0,
                  plant.structure());
  shield.begin_episode(1, 0.0, signals(0.0, 0.0), state(0.0));
  // At rest the response one step ahead is nearly the force over the mass.
  float action[1] = {7.5f};
  CHECK(shield.shape(action));
  CHECK(action[0] == 7.5f);
  CHECK_FALSE(shield.supervising());
  action[0] = 8.5f;
  CHECK_FALSE(shield.shape(action));
  CHECK(shield.supervising());
  CHECK(shield.episode().interventions == 1);
  CHECK(action[0] == 0.0f);  // the fallback's force at rest
}

TEST_CASE("a scripted actor that drives the structure to the limit is stopped before it") {
  TempDir dir;
  const std::string free = train(dir, "free", pump_config({{"limit", {{"value", 3.0}}}}));
  const std::vector<double> free_acc =
      csv_column(free + "/train_timeseries/episode_0001.csv", "abs_acc");
  const size_t crossing = first_index_above(free_acc, 3.0);
  REQUIRE(crossing < free_acc.size());  // unsupervised, the pump crosses the limit
  CHECK(csv_column(free + "/progress.csv", "steps_above_limit")[0] > 0);

  // The supervisor predicts with the prior's (wrong) assumed model, as a user would configure it.
  const Json safety = {{"limit", {{"value", 3.0}}},
                       {"supervisor",
                        {{"trigger", 0.7},
                         {"release", 0.3},
                         {"hold", 10},
                         {"alpha", 0.5},
                         {"fallback", kPaperLqr}}}};
  const std::string run = train(dir, "supervised", pump_config(safety));
  const std::string series = run + "/train_timeseries/episode_0001.csv";
  const std::vector<double> acc = csv_column(series, "abs_acc");
  const std::vector<double> rl = csv_column(series, "force_rl");
  CHECK(first_index_above(acc, 3.0) == acc.size());
  CHECK(csv_column(run + "/progress.csv", "steps_above_limit")[0] == 0);
  CHECK(csv_column(run + "/progress.csv", "supervisor_interventions")[0] >= 1);
  // The first step whose RL part is not the pump's is the first takeover.
  size_t takeover = 0;
  while (takeover < rl.size() && rl[takeover] == Approx(std::sin(0.2 * takeover)).margin(1e-6))
    ++takeover;
  CHECK(takeover < crossing);
  const Json summary = read_json(run + "/summary.json");
  CHECK(summary["safety"]["episodes_exceeding_limit"] == 0);
  CHECK(summary["safety"]["max_peak_response_to_limit"].get<double>() < 1.0);
  CHECK(summary["safety"]["supervised_steps"].get<long>() > 0);
}

TEST_CASE("a fallback switched in on an excited structure is scaled down, not jumped to") {
  const LinearOscillator plant{1.0, 0.0, 100.0};
  SafetyShield shield =
      make_shield({{"limit", {{"value", 10.0}}}, {"supervisor", {{"trigger", 0.8}}}}, nullptr,
                  400.0, plant.structure());
  shield.begin_episode(1, 0.0, signals(0.0, 0.0), state(0.0));
  shield.observe(signals(-0.05, 9.0), state(-0.05));  // measured above the trigger: take over
  REQUIRE(shield.supervising());
  // The fallback asks for 400 x 0.05 = 20 N, predicted to add ~20 m/s² to the ~5 the spring
  // gives: only a fraction of it keeps the response below 8.
  float action[1] = {0.0f};
  CHECK_FALSE(shield.shape(action));
  CHECK(action[0] > 0.0f);
  CHECK(action[0] < 0.25f * 20.0f);
}

TEST_CASE("a monitoring-only or null safety block trains exactly as without one") {
  TempDir dir;
  const auto run = [&](const std::string& name, std::optional<Json> safety) {
    Json config = tiny_config(2);
    if (safety) config["safety"] = *safety;
    write_text(dir.file(name + ".json"), config.dump());
    const CommandResult r =
        run_guidedrl("run " + dir.file(name + ".json") + " --out " + dir.file(name));
    INFO(r.err);
    REQUIRE(r.status == 0);
    Json summary = read_json(dir.file(name + "/summary.json"));
    summary.erase("wall_seconds");
    summary.erase("timing");
    summary.erase("safety");
    return summary;
  };
  const Json plain = run("plain", std::nullopt);
  CHECK(run("null", Json(nullptr)) == plain);
  CHECK(run("monitored", Json{{"limit", {{"fraction_of_uncontrolled", 1.0}}}}) == plain);
  for (const char* column : {"return", "train_peak_abs_acceleration", "critic_loss"}) {
    CHECK(csv_column(dir.file("monitored/progress.csv"), column) ==
          csv_column(dir.file("plain/progress.csv"), column));
  }
  CHECK(csv_column(dir.file("monitored/progress.csv"), "safety_limit") ==
        csv_column(dir.file("plain/progress.csv"), "uncontrolled_peak_abs_acceleration"));
}

TEST_CASE("a supervised run's own resolved config loads again: resume and eval") {
  TempDir dir;
  Json config = tiny_config(2);
  config["safety"] = {{"supervisor", {{"trigger", 0.7}, {"alpha", 0.5}}}};
  write_text(dir.file("config.json"), config.dump());
  const std::string run = dir.file("run");
  REQUIRE(run_guidedrl("run " + dir.file("config.json") + " --out " + run).status == 0);
  // A sweep point resumes from the run directory's config.json, which echoes the fallback (with
  // its weight) and the prediction model.
  const Json resolved = read_json(run + "/config.json");
  CHECK(resolved["safety"]["supervisor"]["fallback"]["alpha"] == 0.5);
  CHECK(resolved["safety"]["supervisor"]["model"]["mass"] == 1.6);
  const CommandResult resumed =
      run_guidedrl("run " + run + "/config.json --out " + run + " --resume");
  INFO(resumed.err);
  CHECK(resumed.status == 0);
  const CommandResult evaluated =
      run_guidedrl("eval " + run + " --record builtin:paper_like_test --out " + dir.file("eval"));
  INFO(evaluated.err);
  CHECK(evaluated.status == 0);
}

TEST_CASE("bad safety blocks are rejected with exit 2, naming the file, the key and the value") {
  TempDir dir;
  const auto rejection = [&](const Json& prior, const Json& safety) {
    Json config = tiny_config(1);
    config["prior"] = prior;
    config["safety"] = safety;
    write_text(dir.file("config.json"), config.dump());
    const CommandResult r =
        run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
    CHECK(r.status == 2);
    CHECK(r.err.find(dir.file("config.json")) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir.file("run")));
    return r.err;
  };
  // An unguided run has no prior to fall back on.
  const std::string no_fallback =
      rejection({{"type", "zero"}}, {{"supervisor", {{"trigger", 0.7}}}});
  CHECK(no_fallback.find("safety.supervisor.fallback") != std::string::npos);
  const std::string release =
      rejection(tiny_config(1)["prior"], {{"supervisor", {{"trigger", 0.7}, {"release", 0.9}}}});
  CHECK(release.find("safety.supervisor.release") != std::string::npos);
  CHECK(release.find("0.9") != std::string::npos);
  Json conflicting = kPaperLqr;
  conflicting["alpha"] = 0.8;
  const std::string weight =
      rejection({{"type", "zero"}}, {{"supervisor", {{"alpha", 0.5}, {"fallback", conflicting}}}});
  CHECK(weight.find("has its own alpha = 0.8") != std::string::npos);
  const std::string kind =
      rejection(tiny_config(1)["prior"], {{"authority", {{"type", "linear"}}}});
  CHECK(kind.find("safety.authority.type") != std::string::npos);
  CHECK(kind.find("ramp") != std::string::npos);
}
