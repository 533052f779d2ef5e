#include "algorithms/common/n_step_buffer.h"

#include <cmath>

namespace guidedrl {

void NStepBuffer::add(Step step, const Sink& sink) {
  if (!steps_.empty() && steps_.back().next_observation != step.observation) {
    while (!steps_.empty()) emit_front(sink);
  }
  const bool ends = step.done || step.ends_chain;
  steps_.push_back(std::move(step));
  if (ends) {
    while (!steps_.empty()) emit_front(sink);
  } else if (static_cast<int>(steps_.size()) == n_) {
    emit_front(sink);
  }
}

void NStepBuffer::emit_front(const Sink& sink) {
  double reward = 0, cost = 0, discount = 1;
  for (const Step& s : steps_) {
    reward += discount * s.reward;
    cost += discount * s.cost;
    discount *= gamma_;
  }
  const Step& first = steps_.front();
  const Step& last = steps_.back();
  // γ (1 - d) = γ^k (1 - done) for the k = steps_.size() steps summed.
  const double k = static_cast<double>(steps_.size());
  const double stored_done = 1.0 - std::pow(gamma_, k - 1.0) * (last.done ? 0.0 : 1.0);
  sink(first.observation.data(), first.action.data(), reward, cost, last.next_observation.data(),
       static_cast<float>(stored_done));
  steps_.pop_front();
}

void NStepBuffer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("pending", torch::tensor({static_cast<int64_t>(steps_.size())}));
  for (size_t i = 0; i < steps_.size(); ++i) {
    const Step& s = steps_[i];
    torch::serialize::OutputArchive step;
    step.write("observation", torch::tensor(s.observation));
    step.write("action", torch::tensor(s.action));
    step.write("next_observation", torch::tensor(s.next_observation));
    step.write("reward_cost", torch::tensor({s.reward, s.cost}, torch::kDouble));
    step.write("flags", torch::tensor({s.done ? 1 : 0, s.ends_chain ? 1 : 0}));
    archive.write("step" + std::to_string(i), step);
  }
}

void NStepBuffer::load(torch::serialize::InputArchive& archive) {
  const auto floats = [](const torch::Tensor& t) {
    return std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
  };
  torch::Tensor pending;
  archive.read("pending", pending);
  steps_.clear();
  for (int64_t i = 0; i < pending[0].item<int64_t>(); ++i) {
    torch::serialize::InputArchive step;
    archive.read("step" + std::to_string(i), step);
    torch::Tensor observation, action, next, reward_cost, flags;
    step.read("observation", observation);
    step.read("action", action);
    step.read("next_observation", next);
    step.read("reward_cost", reward_cost);
    step.read("flags", flags);
    steps_.push_back({floats(observation), floats(action), floats(next),
                      reward_cost[0].item<double>(), reward_cost[1].item<double>(),
                      flags[0].item<int64_t>() != 0, flags[1].item<int64_t>() != 0});
  }
}

}  // namespace guidedrl
