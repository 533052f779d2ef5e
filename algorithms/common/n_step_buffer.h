#pragma once

#include <torch/torch.h>

#include <deque>
#include <functional>
#include <vector>

namespace guidedrl {

// agent.n_step = n > 1: transitions wait here until n consecutive ones are known, then reach the
// replay buffer as one: (s_t, a_t, Σ_{i<n} γ^i r_{t+i}, Σ_{i<n} γ^i c_{t+i}, s_{t+n}). A chain that
// ends sooner (termination, the time limit, or a next transition that does not start where this
// one ended) is flushed with shorter horizons k. The replay buffer's done column then carries the
// discount: 1 - γ^(k-1) (1 - done), so that every update's one-step target r + γ (1 - d) V(s')
// becomes the k-step one r_k + γ^k (1 - done) V(s_{t+k}) unchanged.
class NStepBuffer {
 public:
  struct Step {
    std::vector<float> observation, action, next_observation;
    double reward = 0, cost = 0;
    bool done = false;        // no bootstrap from next_observation
    bool ends_chain = false;  // the episode ends here (terminated or truncated)
  };
  // Receives each n-step transition: observation, action, reward, cost, next observation, done.
  using Sink = std::function<void(const float*, const float*, double, double, const float*, float)>;

  NStepBuffer(int n, double gamma) : n_(n), gamma_(gamma) {}

  void add(Step step, const Sink& sink);
  size_t pending() const { return steps_.size(); }

  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  // Sends the oldest waiting step over the horizon of every step waiting, and drops it.
  void emit_front(const Sink& sink);

  int n_;
  double gamma_;
  std::deque<Step> steps_;
};

}  // namespace guidedrl
