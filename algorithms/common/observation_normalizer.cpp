#include "algorithms/common/observation_normalizer.h"

#include <algorithm>
#include <cmath>

namespace guidedrl {

ObservationNormalizer::ObservationNormalizer(int observation_dim)
    : mean_(observation_dim, 0.0),
      m2_(observation_dim, 0.0),
      mean_f_(observation_dim, 0.0f),
      scale_f_(observation_dim, 1.0f) {}

void ObservationNormalizer::refresh() {
  for (size_t i = 0; i < mean_.size(); ++i) {
    mean_f_[i] = static_cast<float>(mean_[i]);
    // The population variance.
    scale_f_[i] = static_cast<float>(std::sqrt(m2_[i] / static_cast<double>(count_) + kEpsilon));
  }
}

void ObservationNormalizer::add(const float* observation) {
  ++count_;
  for (size_t i = 0; i < mean_.size(); ++i) {
    const double delta = observation[i] - mean_[i];
    mean_[i] += delta / static_cast<double>(count_);
    m2_[i] += delta * (observation[i] - mean_[i]);
  }
  refresh();
}

void ObservationNormalizer::normalise(const float* observation, float* out) const {
  const float clip = static_cast<float>(kClip);
  for (size_t i = 0; i < mean_.size(); ++i) {
    out[i] = std::clamp((observation[i] - mean_f_[i]) / scale_f_[i], -clip, clip);
  }
}

torch::Tensor ObservationNormalizer::normalise(const torch::Tensor& observations) const {
  return ((observations - mean()) / scale()).clamp(-kClip, kClip);
}

// Before any observation: mean 0, scale 1, so that x passes through unchanged.
torch::Tensor ObservationNormalizer::mean() const { return torch::tensor(mean_f_); }
torch::Tensor ObservationNormalizer::scale() const { return torch::tensor(scale_f_); }

void ObservationNormalizer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("count", torch::tensor({count_}));
  archive.write("mean", torch::tensor(mean_, torch::kDouble));
  archive.write("m2", torch::tensor(m2_, torch::kDouble));
}

void ObservationNormalizer::load(torch::serialize::InputArchive& archive) {
  torch::Tensor count, mean, m2;
  archive.read("count", count);
  archive.read("mean", mean);
  archive.read("m2", m2);
  count_ = count[0].item<int64_t>();
  mean_.assign(mean.data_ptr<double>(), mean.data_ptr<double>() + mean.numel());
  m2_.assign(m2.data_ptr<double>(), m2.data_ptr<double>() + m2.numel());
  if (count_ > 0) refresh();
}

}  // namespace guidedrl
