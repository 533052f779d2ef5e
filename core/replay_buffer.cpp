#include "core/replay_buffer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>

#include <cstring>
#include <mutex>
#include <stdexcept>

#include "core/error.h"

namespace guidedrl {

namespace {

void copy_row(torch::Tensor& table, int64_t row, const float* values) {
  const int64_t width = table.size(1);
  std::memcpy(table.data_ptr<float>() + row * width, values, sizeof(float) * width);
}

// out[i] = table[indices[i]], row by row: a plain copy costs less than a tensor operation's
// dispatch, which after an update's matrix products runs from cold caches.
void gather(const torch::Tensor& table, const torch::Tensor& indices, torch::Tensor& out) {
  const int64_t width = table.dim() == 1 ? 1 : table.size(1);
  const float* from = table.data_ptr<float>();
  const int64_t* index = indices.data_ptr<int64_t>();
  float* to = out.data_ptr<float>();
  for (int64_t i = 0; i < indices.numel(); ++i) {
    std::memcpy(to + i * width, from + index[i] * width, sizeof(float) * width);
  }
}

}  // namespace

ReplayBuffer::ReplayBuffer(int64_t capacity, int64_t observation_dim, int64_t action_dim,
                           int64_t batch_size)
    : capacity_(capacity),
      observation_dim_(observation_dim),
      action_dim_(action_dim),
      batch_size_(batch_size),
      observation_(torch::empty({capacity, observation_dim})),
      action_(torch::empty({capacity, action_dim})),
      reward_(torch::empty({capacity})),
      cost_(torch::empty({capacity})),
      next_observation_(torch::empty({capacity, observation_dim})),
      done_(torch::empty({capacity})),
      indices_(torch::zeros({batch_size}, torch::kLong)) {
  if (capacity < 1 || batch_size < 1) {
    throw std::invalid_argument("ReplayBuffer: capacity and batch size must be positive");
  }
  order_.reserve(static_cast<size_t>(capacity));
  batch_ = {torch::empty({batch_size, observation_dim}),
            torch::empty({batch_size, action_dim}),
            torch::empty({batch_size}),
            torch::empty({batch_size}),
            torch::empty({batch_size, observation_dim}),
            torch::empty({batch_size})};
}

void ReplayBuffer::add(const float* observation, const float* action, double reward, double cost,
                       const float* next_observation, float done) {
  const int64_t row = next_;
  copy_row(observation_, row, observation);
  copy_row(action_, row, action);
  copy_row(next_observation_, row, next_observation);
  reward_.data_ptr<float>()[row] = static_cast<float>(reward);
  cost_.data_ptr<float>()[row] = static_cast<float>(cost);
  done_.data_ptr<float>()[row] = done;
  if (size_ < capacity_) order_.push_back(size_++);
  next_ = (next_ + 1) % capacity_;
}

const ReplayBatch& ReplayBuffer::sample(torch::Generator& generator, bool with_replacement) {
  if (size_ == 0 || (!with_replacement && size_ < batch_size_)) {
    throw std::logic_error(
        fmt::format("ReplayBuffer: cannot draw {} transitions {} replacement "
                    "from {} stored",
                    batch_size_, with_replacement ? "with" : "without", size_));
  }
  auto* engine = at::check_generator<at::CPUGeneratorImpl>(generator);
  std::lock_guard<std::mutex> lock(generator.mutex());
  int64_t* index = indices_.data_ptr<int64_t>();
  // random64() % n is uniform up to a bias of n / 2^64, far below anything measurable here.
  const auto below = [&](int64_t n) { return static_cast<int64_t>(engine->random64() % n); };
  for (int64_t i = 0; i < batch_size_; ++i) {
    if (with_replacement) {
      index[i] = below(size_);
    } else {
      std::swap(order_[i], order_[i + below(size_ - i)]);
      index[i] = order_[i];
    }
  }
  gather(observation_, indices_, batch_.observation);
  gather(action_, indices_, batch_.action);
  gather(reward_, indices_, batch_.reward);
  gather(cost_, indices_, batch_.cost);
  gather(next_observation_, indices_, batch_.next_observation);
  gather(done_, indices_, batch_.done);
  return batch_;
}

void ReplayBuffer::save(torch::serialize::OutputArchive& archive) const {
  // Only the stored rows, copied: a view would serialise the whole preallocated storage.
  const auto stored = [&](const torch::Tensor& t) { return t.narrow(0, 0, size_).clone(); };
  archive.write("shape", torch::tensor({capacity_, observation_dim_, action_dim_, batch_size_}));
  archive.write("cursor", torch::tensor({size_, next_}));
  archive.write("observation", stored(observation_));
  archive.write("action", stored(action_));
  archive.write("reward", stored(reward_));
  archive.write("cost", stored(cost_));
  archive.write("next_observation", stored(next_observation_));
  archive.write("done", stored(done_));
  archive.write("order", torch::tensor(order_, torch::kLong));
}

void ReplayBuffer::load(torch::serialize::InputArchive& archive, const std::string& where) {
  torch::Tensor shape, cursor;
  archive.read("shape", shape);
  archive.read("cursor", cursor);
  const auto s = shape.accessor<int64_t, 1>();
  if (s[0] != capacity_ || s[1] != observation_dim_ || s[2] != action_dim_ || s[3] != batch_size_) {
    throw InputError(fmt::format(
        "{}: replay buffer of capacity {}, observation_dim {}, action_dim {}, batch {}; this "
        "agent has {}, {}, {}, {} (load into an agent built from the same config)",
        where, s[0], s[1], s[2], s[3], capacity_, observation_dim_, action_dim_, batch_size_));
  }
  size_ = cursor[0].item<int64_t>();
  next_ = cursor[1].item<int64_t>();
  const auto restore = [&](const char* key, torch::Tensor& table) {
    torch::Tensor saved;
    archive.read(key, saved);
    table.narrow(0, 0, size_).copy_(saved);
  };
  restore("observation", observation_);
  restore("action", action_);
  restore("reward", reward_);
  restore("cost", cost_);
  restore("next_observation", next_observation_);
  restore("done", done_);
  torch::Tensor order;
  archive.read("order", order);
  order_.assign(order.data_ptr<int64_t>(), order.data_ptr<int64_t>() + order.numel());
}

}  // namespace guidedrl
