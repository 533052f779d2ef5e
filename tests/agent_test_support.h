// Helpers shared by the agent tests: in-memory configs, a synthetic ground-motion record, and a
// minimal training loop (act, step, observe, update once per step after learning_starts).
#pragma once

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/agent.h"
#include "core/config.h"
#include "core/env.h"
#include "core/prior.h"
#include "test_support.h"

namespace guidedrl::testing {

inline ConfigDocument json_document(const std::string& text) {
  at::set_num_threads(1);
  ConfigDocument doc;
  doc.root = Json::parse(text);
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", ""});
  return doc;
}

// An agent built through the registry from the JSON text of its `agent` block.
inline std::unique_ptr<Agent> make_agent_from_json(const std::string& agent_json,
                                                   const AgentSpec& spec) {
  ConfigDocument doc = json_document("{\"agent\": " + agent_json + "}");
  ConfigReader block = doc.reader("agent");
  return make_agent(block, spec);
}

// An agent block of `type` with small networks (2 × 32) and batch 32, for fast tests.
inline std::string small_agent_json(const std::string& type) {
  return R"({"type": ")" + type +
         R"(", "batch_size": 32, "actor": {"widths": [32, 32]}, "critic": {"widths": [32, 32]}})";
}

// An agent of a known type (LacAgent, SacAgent, ...) through the registry.
template <class AgentType>
std::unique_ptr<AgentType> make_typed_agent(const std::string& agent_json, const AgentSpec& spec) {
  auto agent = make_agent_from_json(agent_json, spec);
  return std::unique_ptr<AgentType>(dynamic_cast<AgentType*>(agent.release()));
}

// `out` as it reads back from a checkpoint file.
inline torch::serialize::InputArchive reread(torch::serialize::OutputArchive& out) {
  std::ostringstream bytes;
  out.save_to(bytes);
  std::istringstream in_bytes(bytes.str());
  torch::serialize::InputArchive in;
  in.load_from(in_bytes);
  return in;
}

// A decaying sine sweep through the Duffing plant's resonance (10 rad/s), as a record CSV.
inline std::string write_sweep_record(const std::string& directory, double seconds,
                                      double amplitude) {
  const std::string path = directory + "/sweep.csv";
  std::ofstream out(path);
  out << "time_s,ground_accel_m_s2\n";
  const double dt = 0.02;
  const int samples = static_cast<int>(std::lround(seconds / dt)) + 1;
  for (int i = 0; i < samples; ++i) {
    const double t = i * dt;
    const double phase = 2.0 * M_PI * (1.0 * t + 0.5 * (2.2 - 1.0) * t * t / seconds);
    out << t << "," << amplitude * std::exp(-t / seconds) * std::sin(phase) << "\n";
  }
  return path;
}

// The paper's Duffing plant (paper-method §1, §5) under a record, as an `env` block.
inline std::string duffing_env_json(const std::string& record, int steps) {
  return R"({"type": "duffing", "mass": 1, "damping": 0.4, "stiffness": 100,
             "cubic_stiffness": 1, "dt": 0.02, "history": 4, "steps": )" +
         std::to_string(steps) + R"(, "ground_motion": {"type": "record", "interpolation":
         "hold", "path": ")" +
         record + "\"}}";
}

struct EnvAndPrior {
  std::shared_ptr<const Prior> prior;
  std::unique_ptr<Env> env;
};

// Builds the env and, when the document has a `prior` block, its prior, designed for the env's
// PriorContext (state, forces, control period), as a run does.
inline EnvAndPrior make_env_and_prior(ConfigDocument& doc) {
  EnvAndPrior out;
  ConfigReader env_block = doc.reader("env");
  out.env = make_env(env_block, [&](const PriorContext& context) {
    if (doc.root.contains("prior")) {
      ConfigReader prior_block = doc.reader("prior");
      out.prior = make_prior(prior_block, context);
    }
    return out.prior;
  });
  return out;
}

struct EpisodeSummary {
  double cost = 0.0;          // summed over the episode
  double peak_abs_acc = 0.0;  // max |absolute acceleration|
  int steps = 0;
};

// One episode from reset(seed). With `train`, every transition is observed and, once
// `learning_starts` transitions are stored, the agent updates once per step; `on_update` sees
// each update's stats.
inline EpisodeSummary run_episode(
    Env& env, Agent& agent, uint64_t seed, bool deterministic, bool train,
    int64_t learning_starts = 0,
    const std::function<void(const UpdateStats&)>& on_update = nullptr) {
  const auto& names = env.signal_names();
  const size_t abs_acc = std::find(names.begin(), names.end(), "abs_acc") - names.begin();
  std::vector<float> observation = env.reset(seed);
  std::vector<float> action(env.action_dim());
  EpisodeSummary summary;
  for (;;) {
    agent.act(observation.data(), deterministic, action.data());
    const Step& step = env.step(action.data());
    summary.cost += step.info.cost;
    summary.peak_abs_acc = std::max(summary.peak_abs_acc, std::abs(step.info.signals[abs_acc]));
    ++summary.steps;
    if (train) {
      Transition t;
      t.observation = observation.data();
      t.action = action.data();
      t.reward = step.reward;
      t.cost = step.info.cost;
      t.next_observation = step.observation.data();
      t.terminated = step.terminated;
      t.truncated = step.truncated;
      agent.observe(t);
      if (agent.stored_transitions() >= learning_starts) {
        const UpdateStats stats = agent.update();
        if (on_update) on_update(stats);
      }
    }
    if (step.terminated || step.truncated) break;
    observation = step.observation;
  }
  return summary;
}

// An agent block: `base` JSON with `patch` merged over it (RFC 7386).
inline std::string patched(const std::string& base, const std::string& patch) {
  Json block = Json::parse(base);
  block.merge_patch(Json::parse(patch));
  return block.dump();
}

// Feeds `count` transitions with random observations (drawn from `seed`), the agent's own
// exploring actions, and costs >= 0 that depend on observation and action.
inline void observe_random_transitions(Agent& agent, const AgentSpec& spec, int count,
                                       uint64_t seed) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  std::vector<float> action(spec.action_dim);
  for (int i = 0; i < count; ++i) {
    const torch::Tensor obs = torch::randn({spec.observation_dim}, gen);
    const torch::Tensor next = torch::randn({spec.observation_dim}, gen);
    agent.act(obs.data_ptr<float>(), false, action.data());
    Transition t;
    t.observation = obs.data_ptr<float>();
    t.action = action.data();
    t.cost = obs.abs().mean().item<double>() + 0.1 * std::abs(action[0]);
    t.reward = -t.cost;
    t.next_observation = next.data_ptr<float>();
    t.truncated = i % 50 == 49;
    agent.observe(t);
  }
}

// One-step episodes (each terminated) with reward -(a - 0.5)² whatever the state, for a
// one-dimensional action: the best action is 0.5. `own` false marks every step as the
// supervisor's.
inline void observe_bandit(Agent& agent, const AgentSpec& spec, int count, uint64_t seed,
                           bool own = true) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  float action = 0;
  for (int i = 0; i < count; ++i) {
    const torch::Tensor obs = torch::randn({spec.observation_dim}, gen);
    agent.act(obs.data_ptr<float>(), false, &action);
    const double reward = -(action - 0.5) * (action - 0.5);
    agent.observe(
        {obs.data_ptr<float>(), &action, reward, -reward, obs.data_ptr<float>(), true, false, own});
  }
}

inline std::vector<torch::Tensor> snapshot(const torch::nn::Module& module) {
  std::vector<torch::Tensor> out;
  for (const auto& p : module.parameters()) out.push_back(p.detach().clone());
  return out;
}

// How many parameter tensors of `module` differ from `before`.
inline size_t changed_tensors(const std::vector<torch::Tensor>& before,
                              const torch::nn::Module& module) {
  const auto now = module.parameters();
  size_t changed = 0;
  for (size_t i = 0; i < now.size(); ++i) changed += !torch::equal(before[i], now[i]);
  return changed;
}

// Largest element-wise difference between the parameters of two modules of the same layout.
inline double max_parameter_difference(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  double worst = 0.0;
  for (size_t i = 0; i < pa.size(); ++i) {
    const double difference = (pa[i] - pb[i]).abs().max().item<double>();
    if (std::isnan(difference)) return difference;  // std::max would drop it
    worst = std::max(worst, difference);
  }
  return worst;
}

// Largest deviation of `target` from (1 - tau) · target_before + tau · source, element-wise.
inline double polyak_deviation(const std::vector<torch::Tensor>& target_before,
                               const torch::nn::Module& source, const torch::nn::Module& target,
                               double tau) {
  const auto s = source.parameters(), t = target.parameters();
  double worst = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    const torch::Tensor expected = (1.0 - tau) * target_before[i] + tau * s[i];
    worst = std::max(worst, (t[i] - expected).abs().max().item<double>());
  }
  return worst;
}

}  // namespace guidedrl::testing
