#include "policies/flat_adam.h"

#include <cmath>

namespace guidedrl {

FlatAdam::FlatAdam(torch::nn::Module& module, double learning_rate)
    : parameters_(module),
      exp_avg_(torch::zeros({parameters_.size()})),
      exp_avg_sq_(torch::zeros({parameters_.size()})),
      learning_rate_(learning_rate) {}

void FlatAdam::zero_grad() {
  parameters_.bind();
  parameters_.gradients().zero_();
}

void FlatAdam::step() {
  parameters_.bind();
  ++steps_;
  // torch::optim::Adam::step's float arithmetic, fused into one pass over the whole buffer:
  // m ← β1 m + (1 - β1) g, v ← β2 v + (1 - β2) g², p ← p - lr/(1 - β1ᵗ) · m / (√v/√(1 - β2ᵗ) + ε).
  const double bias_correction1 = 1.0 - std::pow(kBeta1, static_cast<double>(steps_));
  const double bias_correction2 = 1.0 - std::pow(kBeta2, static_cast<double>(steps_));
  const float beta1 = kBeta1, beta2 = kBeta2, epsilon = kEpsilon;
  const float rest1 = 1.0 - kBeta1, rest2 = 1.0 - kBeta2;
  const float root_correction2 = std::sqrt(bias_correction2);
  const float step_size = -learning_rate_ / bias_correction1;
  const float* __restrict g = parameters_.gradients().data_ptr<float>();
  float* __restrict m = exp_avg_.data_ptr<float>();
  float* __restrict v = exp_avg_sq_.data_ptr<float>();
  float* __restrict p = parameters_.values().data_ptr<float>();
  const int64_t n = parameters_.size();
  for (int64_t i = 0; i < n; ++i) {
    m[i] = m[i] * beta1 + rest1 * g[i];
    v[i] = v[i] * beta2 + rest2 * (g[i] * g[i]);
    p[i] += step_size * m[i] / (std::sqrt(v[i]) / root_correction2 + epsilon);
  }
}

void FlatAdam::save(torch::serialize::OutputArchive& archive) const {
  archive.write("exp_avg", exp_avg_);
  archive.write("exp_avg_sq", exp_avg_sq_);
  archive.write("steps", torch::tensor({steps_}));
  archive.write("learning_rate", torch::tensor({learning_rate_}, torch::kDouble));
}

void FlatAdam::load(torch::serialize::InputArchive& archive) {
  torch::Tensor m, v, steps, lr;
  archive.read("exp_avg", m);
  archive.read("exp_avg_sq", v);
  archive.read("steps", steps);
  archive.read("learning_rate", lr);
  if (m.numel() != parameters_.size() || v.numel() != parameters_.size()) {
    throw std::runtime_error("optimiser state for a network of another size");
  }
  exp_avg_.copy_(m);
  exp_avg_sq_.copy_(v);
  steps_ = steps[0].item<int64_t>();
  learning_rate_ = lr[0].item<double>();
}

}  // namespace guidedrl
