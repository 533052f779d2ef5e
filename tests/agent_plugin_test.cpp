// A new algorithm and a new prior need no edit to core/ or experiments/: both are defined and
// registered here, in the test (as they would be in algorithms/NAME/ or policies/control/), and
// run through the trainer from the same config as LAC.
#include <torch/script.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "agent_test_support.h"
#include "core/agent.h"
#include "core/error.h"
#include "core/files.h"
#include "core/prior.h"
#include "experiments/trainer.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

int toy_updates = 0;

// A newcomer's agent, written only against core/agent.h, the registry and LibTorch, with its own
// replay vector and its own Adam. It controls by u = -gain · (newest absolute acceleration), the
// first observation entry, and learns a model of the plant: the next absolute acceleration from
// the observation. The loss it reports ("fit_loss") must fall as it trains.
class ToyAgent : public Agent {
 public:
  ToyAgent(double gain, const AgentSpec& spec)
      : gain_(gain),
        spec_(spec),
        model_(torch::nn::Linear(spec.observation_dim, 16), torch::nn::Tanh(),
               torch::nn::Linear(16, 1)),
        optimizer_(model_->parameters(), torch::optim::AdamOptions(1e-2)) {}

  static std::unique_ptr<Agent> create(ConfigReader& block, const AgentSpec& spec) {
    return std::make_unique<ToyAgent>(block.number("gain", 0.05, Range::non_negative()), spec);
  }

  void act(const float* observation, bool, float* action) override {
    action[0] = static_cast<float>(-gain_ * observation[0]);
  }
  // Inputs and target in units of 0.01 m/s², about 1 on this plant.
  void observe(const Transition& t) override {
    for (int i = 0; i < spec_.observation_dim; ++i) observations_.push_back(100 * t.observation[i]);
    targets_.push_back(100 * t.next_observation[0]);
  }
  int64_t stored_transitions() const override { return static_cast<int64_t>(targets_.size()); }
  std::vector<std::string> stat_names() const override { return {"fit_loss"}; }
  // One Adam step on a random batch o  // One Adam step on a random batch of 32; reports the
  // batch's loss before the step.
  UpdateStats update() override {
    ++toy_updates;
    const int64_t n = stored_transitions();
    const torch::Tensor rows = torch::randint(n, {32}, torch::kLong);
    const torch::Tensor s = torch::from_blob(observations_.data(), {n, spec_.observation_dim});
    const torch::Tensor y = torch::from_blob(targets_.data(), {n});
    const torch::Tensor loss =
        (model_->forward(s.index_select(0, rows)).squeeze(-1) - y.index_select(0, rows))
            .square()
            .mean();
    optimizer_.zero_grad();
    loss.backward();
    optimizer_.step();
    return {{"fit_loss", loss.item<double>()}};
  }
  void save(const std::string& directory) const override {
    std::filesystem::create_directories(directory);
    torch::serialize::OutputArchive archive, model, optimizer;
    model_->save(model);
    optimizer_.save(optimizer);
    archive.write("model", model);
    archive.write("optimizer", optimizer);
    archive.write("observations", torch::tensor(observations_));
    archive.write("targets", torch::tensor(targets_));
    archive.save_to(directory + "/toy.pt");
  }
  void load(const std::string& directory) override {
    torch::serialize::InputArchive archive, model, optimizer;
    archive.load_from(directory + "/toy.pt");
    archive.read("model", model);
    archive.read("optimizer", optimizer);
    model_->load(model);
    optimizer_.load(optimizer);
    torch::Tensor observations, targets;
    archive.read("observations", observations);
    archive.read("targets", targets);
    observations_.assign(observations.data_ptr<float>(),
                         observations.data_ptr<float>() + observations.numel());
    targets_.assign(targets.data_ptr<float>(), targets.data_ptr<float>() + targets.numel());
  }
  void export_policy(const std::string& path) const override {
    torch::jit::Module module("Toy");
    module.define(
        "def forward(self, observation: Tensor) -> Tensor:\n"
        "    return observation[:, 0:1] * " +
        std::to_string(-gain_) + "\n");
    module.save(path);
  }

 private:
  double gain_;
  AgentSpec spec_;
  torch::nn::Sequential model_;
  torch::optim::Adam optimizer_;
  std::vector<float> observations_, targets_;
};

// A damper on the measured velocity: force = -α · c · x'.
class ToyDamper : public Prior {
 public:
  ToyDamper(double alpha, double damping) : alpha_(alpha), damping_(damping) {}
  void act(const double* state, double* force) const override {
    force[0] = -alpha_ * damping_ * state[1];
  }
  double alpha() const override { return alpha_; }

 private:
  double alpha_, damping_;
};

std::unique_ptr<Prior> create_damper(ConfigReader& block, const PriorContext&) {
  const double alpha = block.number("alpha", 1.0, Range::closed(0.0, 1.0));
  return std::make_unique<ToyDamper>(alpha, block.number("damping", 2.0, Range::non_negative()));
}

GUIDEDRL_REGISTER(AgentRegistry, "toy_agent", &ToyAgent::create);
GUIDEDRL_REGISTER(PriorRegistry, "toy_damper", create_damper);

// A run config as `guidedrl run` would load it from `directory`/test.json.
ConfigDocument run_config(const std::string& directory, const Json& agent, const Json& prior) {
  ConfigDocument doc = json_document("{}");
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", directory});
  doc.root = {
      {"seed", 1},
      {"env",
       {{"type", "duffing"},
        {"steps", 60},
        {"ground_motion",
         {{"type", "record"}, {"path", "builtin:paper_like_train"}, {"interpolation", "hold"}}}}},
      {"prior", prior},
      {"agent", agent},
      {"train", {{"episodes", 4}, {"learning_starts", 20}, {"checkpoint_every", 1}}},
      {"eval", {{"every", 1}}}};
  return doc;
}

}  // namespace

TEST_CASE("a toy agent and a toy prior registered in a test train through the trainer") {
  const TempDir scratch;
  const std::string& dir = scratch.path();
  ConfigDocument doc = run_config(dir, {{"type", "toy_agent"}, {"gain", 0.05}},
                                  {{"type", "toy_damper"}, {"alpha", 0.5}});
  toy_updates = 0;
  Trainer trainer(std::move(doc), dir + "/run");
  REQUIRE(trainer.run(false) == 0);
  // 4 episodes of 60 steps; updates once more than 20 transitions are stored.
  CHECK(toy_updates == 240 - 20);
  // Its own stat is logged, and it learns: the fit improves from the first episode to the last.
  const std::vector<double> fit = csv_column(dir + "/run/progress.csv", "fit_loss");
  REQUIRE(fit.size() == 4);
  CHECK(fit.back() < 0.5 * fit.front());
  CHECK(std::filesystem::exists(dir + "/run/checkpoints/last/agent/toy.pt"));
  const Json config = Json::parse(std::ifstream(dir + "/run/config.json"));
  CHECK(config["agent"]["gain"] == 0.05);
  CHECK(config["prior"]["damping"] == 2.0);  // the toy prior's default, echoed

  torch::jit::Module policy = torch::jit::load(dir + "/run/policy.ts.pt");
  const torch::Tensor obs = torch::randn({5, 16});
  const torch::Tensor action = policy.forward({obs}).toTensor();
  CHECK(torch::allclose(action, -0.05 * obs.narrow(1, 0, 1)));
}

TEST_CASE("the trainer builds LAC from the same config path, and rejects a toy's typo") {
  const TempDir scratch;
  const std::string& dir = scratch.path();
  const Json lac = {{"type", "lac"},
                    {"batch_size", 16},
                    {"actor", {{"widths", {16, 16}}}},
                    {"critic", {{"widths", {16, 16}}}}};
  Trainer trainer(run_config(dir, lac, {{"type", "toy_damper"}, {"alpha", 0.5}}), dir + "/run");
  REQUIRE(trainer.run(false) == 0);
  CHECK(std::filesystem::exists(dir + "/run/checkpoints/last/agent/agent.pt"));

  CHECK_THROWS_WITH(
      Trainer(run_config(dir, {{"type", "toy_agent"}, {"gian", 1}}, {{"type", "toy_damper"}}),
              dir + "/typo"),
      Catch::StartsWith("test.json: agent.gian: unknown key; did you mean "
                        "\"agent.gain\"?"));
}
