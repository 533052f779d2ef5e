#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

namespace guidedrl {

// One sampled batch; the tensors are owned by the buffer and overwritten by the next sample.
struct ReplayBatch {
  torch::Tensor observation;       // [B, observation_dim]
  torch::Tensor action;            // [B, action_dim], normalised to [-1, 1]
  torch::Tensor reward;            // [B]
  torch::Tensor cost;              // [B]
  torch::Tensor next_observation;  // [B, observation_dim]
  torch::Tensor done;              // [B], 1 where there is no bootstrap from next_observation
};

// A ring buffer of transitions in preallocated contiguous tensors. Sampling is uniform over
// the stored transitions, with or without replacement, draws from the caller's generator and
// gathers into persistent batch tensors: no memory is allocated per transition or per sample.
class ReplayBuffer {
 public:
  ReplayBuffer(int64_t capacity, int64_t observation_dim, int64_t action_dim, int64_t batch_size);

  // Overwrites the oldest transition once the buffer is full. `done` is 1 where there is no
  // bootstrap from next_observation, 0 where there is; a multi-step transition stores
  // 1 - γ^(k-1) (1 - done) to discount its bootstrap by γ^k in a one-step target.
  void add(const float* observation, const float* action, double reward, double cost,
           const float* next_observation, float done);
  const ReplayBatch& sample(torch::Generator& generator, bool with_replacement);

  int64_t size() const { return size_; }
  // Row indices of the last sample, [B].
  const torch::Tensor& indices() const { return indices_; }

  // The stored transitions and the sampler's state. load() requires the same capacity and
  // dimensions and reports a mismatch as an InputError naming `where`.
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive, const std::string& where);

 private:
  int64_t capacity_, observation_dim_, action_dim_, batch_size_;
  int64_t size_ = 0;
  int64_t next_ = 0;  // row the next transition is written to
  torch::Tensor observation_, action_, reward_, cost_, next_observation_, done_;
  // A permutation of the stored rows; a partial Fisher-Yates shuffle of its front gives a sample
  // without replacement in O(B), and it stays a permutation from one sample to the next.
  std::vector<int64_t> order_;
  torch::Tensor indices_;
  ReplayBatch batch_;
};

}  // namespace guidedrl
