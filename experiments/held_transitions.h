#pragma once

#include <vector>

#include "core/agent.h"

namespace guidedrl {

// Transitions held back until an episode ends (train.store = "episode_end"), copied into flat
// arrays that keep their capacity from one episode to the next: nothing is allocated per step
// once the first episode has filled them.
class HeldTransitions {
 public:
  HeldTransitions(int observation_dim, int action_dim)
      : observation_dim_(observation_dim), action_dim_(action_dim) {}

  void clear() { size_ = 0; }
  size_t size() const { return size_; }

  void push_back(const Transition& t) {
    const size_t o = static_cast<size_t>(observation_dim_), a = static_cast<size_t>(action_dim_);
    if (size_ == flags_.size()) {
      observations_.resize(observations_.size() + o);
      next_observations_.resize(next_observations_.size() + o);
      actions_.resize(actions_.size() + a);
      rewards_.resize(size_ + 1);
      costs_.resize(size_ + 1);
      flags_.resize(size_ + 1);
    }
    std::copy(t.observation, t.observation + o, observations_.begin() + size_ * o);
    std::copy(t.next_observation, t.next_observation + o, next_observations_.begin() + size_ * o);
    std::copy(t.action, t.action + a, actions_.begin() + size_ * a);
    rewards_[size_] = t.reward;
    costs_[size_] = t.cost;
    flags_[size_] = {t.terminated, t.truncated, t.own_action};
    ++size_;
  }

  Transition get(size_t i) const {
    const size_t o = static_cast<size_t>(observation_dim_), a = static_cast<size_t>(action_dim_);
    return {observations_.data() + i * o,
            actions_.data() + i * a,
            rewards_[i],
            costs_[i],
            next_observations_.data() + i * o,
            flags_[i].terminated,
            flags_[i].truncated,
            flags_[i].own_action};
  }

 private:
  struct Flags {
    bool terminated, truncated, own_action;
  };
  int observation_dim_, action_dim_;
  size_t size_ = 0;
  std::vector<float> observations_, next_observations_, actions_;
  std::vector<double> rewards_, costs_;
  std::vector<Flags> flags_;
};

}  // namespace guidedrl
