#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "policies/networks/actor_export.h"

namespace guidedrl {

// agent.observation_normalization = "running": observations are standardised by the running mean
// and variance of every observation the agent has been shown, clipped to ±kClip, as
// Stable-Baselines3's VecNormalize does. The agent's networks see only normalised observations;
// the replay buffer keeps raw ones and normalises each batch with the statistics of the moment,
// and the exported policy carries the statistics it was saved with.
class ObservationNormalizer {
 public:
  static constexpr double kClip = 10.0;
  static constexpr double kEpsilon = 1e-8;

  explicit ObservationNormalizer(int observation_dim);

  // Adds one observation to the statistics (Welford's update, in double).
  void add(const float* observation);
  // (x - mean) / sqrt(var + ε), clipped; `out` may be `observation`.
  void normalise(const float* observation, float* out) const;
  // The same for a batch [B, observation_dim], as a new tensor.
  torch::Tensor normalise(const torch::Tensor& observations) const;
  // The statistics as float tensors [observation_dim]: mean and sqrt(var + ε).
  torch::Tensor mean() const;
  torch::Tensor scale() const;
  // What an exported policy applies to its input to do the same.
  InputStandardization standardization() const { return {mean(), scale(), kClip}; }

  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  // mean and sqrt(var + ε) as floats, from the double statistics.
  void refresh();

  int64_t count_ = 0;
  std::vector<double> mean_, m2_;  // Σ (x - mean)² so far
  std::vector<float> mean_f_, scale_f_;
};

}  // namespace guidedrl
