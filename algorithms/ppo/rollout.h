#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "core/agent.h"

namespace guidedrl {

// PPO's rollout: the transitions since the last update, in the order they happened, with what
// the policy gave them when they were observed. A transition whose observation is not its
// predecessor's next observation (a new episode, or steps the agent was not shown) starts a new
// chain: GAE never runs across it.
class Rollout {
 public:
  Rollout(int observation_dim, int action_dim);

  // `t` as the env gave it (its observations decide the chains); `observation` and
  // `next_observation` as the networks see them (normalised or t's own), `u` the pre-squash action
  // (atanh of the action in [-1, 1]), `log_prob` its log π at the time, `reward` the reward the
  // learner sees; t.own_action false for a supervisor's step.
  void add(const Transition& t, const float* observation, const float* next_observation,
           const float* u, double log_prob, double reward);
  int64_t size() const { return static_cast<int64_t>(log_prob_.size()); }
  // Removes the oldest n transitions (those an update cycle has used).
  void drop_front(int64_t n);

  // The oldest n transitions as tensors [n, ...] (copies).
  struct Batch {
    torch::Tensor observation, next_observation, u, log_prob, reward;
    torch::Tensor terminated;  // 1: no bootstrap from next_observation
    torch::Tensor chain_ends;  // 1: the next transition does not continue this one (or none)
    torch::Tensor own_action;  // 1: the agent's own action, 0: the supervisor's
  };
  Batch front(int64_t n) const;

  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  // Calls f(key, column) for every column the checkpoint holds (const or not, as `self`).
  template <class Self, class F>
  static void for_each_column(Self& self, F f) {
    f("observation", self.observation_);
    f("next_observation", self.next_observation_);
    f("u", self.u_);
    f("log_prob", self.log_prob_);
    f("reward", self.reward_);
    f("terminated", self.terminated_);
    f("starts_chain", self.starts_chain_);
    f("own_action", self.own_action_);
    f("last_next_observation", self.last_next_observation_);
  }

  int observation_dim_, action_dim_;
  std::vector<float> observation_, next_observation_, u_, log_prob_, reward_;
  std::vector<float> terminated_, starts_chain_, own_action_;
  std::vector<float> last_next_observation_;  // of the last transition added, as the env gave it
  bool truncated_before_ = false;  // whether the last transition added ended a truncated episode
};

// Generalised advantage estimation (Schulman et al. 2016) over one rollout [n]:
// δ_t = r_t + γ (1 - terminated_t) V(s'_t) - V(s_t), A_t = δ_t + γ λ (1 - terminated_t)
// (1 - chain_ends_t) A_{t+1}. Returns A; the value targets are A + V(s).
torch::Tensor generalised_advantages(const torch::Tensor& reward, const torch::Tensor& value,
                                     const torch::Tensor& next_value,
                                     const torch::Tensor& terminated,
                                     const torch::Tensor& chain_ends, double gamma, double lambda);

}  // namespace guidedrl
