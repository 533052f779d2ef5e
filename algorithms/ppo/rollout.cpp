#include "algorithms/ppo/rollout.h"

#include <algorithm>

namespace guidedrl {

namespace {

torch::Tensor rows(const std::vector<float>& values, int64_t n, int64_t width) {
  return torch::from_blob(const_cast<float*>(values.data()), {n, width}).clone();
}

torch::Tensor column(const std::vector<float>& values, int64_t n) {
  return torch::from_blob(const_cast<float*>(values.data()), {n}).clone();
}

void write_vector(torch::serialize::OutputArchive& archive, const char* key,
                  const std::vector<float>& values) {
  archive.write(key, column(values, static_cast<int64_t>(values.size())));
}

void read_vector(torch::serialize::InputArchive& archive, const char* key,
                 std::vector<float>& values) {
  torch::Tensor saved;
  archive.read(key, saved);
  values.assign(saved.data_ptr<float>(), saved.data_ptr<float>() + saved.numel());
}

}  // namespace

Rollout::Rollout(int observation_dim, int action_dim)
    : observation_dim_(observation_dim), action_dim_(action_dim) {}

void Rollout::add(const Transition& t, const float* observation, const float* next_observation,
                  const float* u, double log_prob, double reward) {
  const size_t o = static_cast<size_t>(observation_dim_);
  // A truncated episode's next observation may equal the next reset's: it still starts anew.
  const bool continues =
      !log_prob_.empty() && terminated_.back() == 0.0f && !truncated_before_ &&
      std::equal(t.observation, t.observation + o, last_next_observation_.begin());
  observation_.insert(observation_.end(), observation, observation + o);
  next_observation_.insert(next_observation_.end(), next_observation, next_observation + o);
  u_.insert(u_.end(), u, u + action_dim_);
  log_prob_.push_back(static_cast<float>(log_prob));
  reward_.push_back(static_cast<float>(reward));
  terminated_.push_back(t.terminated ? 1.0f : 0.0f);
  starts_chain_.push_back(continues ? 0.0f : 1.0f);
  own_action_.push_back(t.own_action ? 1.0f : 0.0f);
  last_next_observation_.assign(t.next_observation, t.next_observation + o);
  truncated_before_ = t.truncated;
}

void Rollout::drop_front(int64_t n) {
  const auto erase = [n](std::vector<float>& v, int64_t width) {
    v.erase(v.begin(), v.begin() + n * width);
  };
  erase(observation_, observation_dim_);
  erase(next_observation_, observation_dim_);
  erase(u_, action_dim_);
  for (auto* v : {&log_prob_, &reward_, &terminated_, &starts_chain_, &own_action_}) erase(*v, 1);
}

Rollout::Batch Rollout::front(int64_t n) const {
  Batch b;
  b.observation = rows(observation_, n, observation_dim_);
  b.next_observation = rows(next_observation_, n, observation_dim_);
  b.u = rows(u_, n, action_dim_);
  b.log_prob = column(log_prob_, n);
  b.reward = column(reward_, n);
  b.terminated = column(terminated_, n);
  b.own_action = column(own_action_, n);
  // Transition t ends its chain where t + 1 starts one; the last of the n always does.
  std::vector<float> ends(static_cast<size_t>(n), 1.0f);
  for (int64_t t = 0; t + 1 < n; ++t) ends[t] = starts_chain_[t + 1];
  b.chain_ends = column(ends, n);
  return b;
}

void Rollout::save(torch::serialize::OutputArchive& archive) const {
  for_each_column(*this, [&](const char* key, const std::vector<float>& column) {
    write_vector(archive, key, column);
  });
  archive.write("truncated_before", torch::tensor({truncated_before_ ? 1 : 0}));
}

void Rollout::load(torch::serialize::InputArchive& archive) {
  for_each_column(*this, [&](const char* key, std::vector<float>& column) {
    read_vector(archive, key, column);
  });
  torch::Tensor truncated;
  archive.read("truncated_before", truncated);
  truncated_before_ = truncated[0].item<int64_t>() != 0;
}

torch::Tensor generalised_advantages(const torch::Tensor& reward, const torch::Tensor& value,
                                     const torch::Tensor& next_value,
                                     const torch::Tensor& terminated,
                                     const torch::Tensor& chain_ends, double gamma, double lambda) {
  const int64_t n = reward.size(0);
  const torch::Tensor bootstrap = 1.0 - terminated;
  const torch::Tensor delta = reward + gamma * bootstrap * next_value - value;
  const torch::Tensor carry = gamma * lambda * bootstrap * (1.0 - chain_ends);
  torch::Tensor advantage = torch::empty({n});
  auto a = advantage.accessor<float, 1>();
  const auto d = delta.accessor<float, 1>();
  const auto c = carry.accessor<float, 1>();
  float next = 0.0f;
  for (int64_t t = n - 1; t >= 0; --t) {
    next = d[t] + c[t] * next;
    a[t] = next;
  }
  return advantage;
}

}  // namespace guidedrl
