#include "policies/optim/flat_adam.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <stdexcept>

#include "policies/optim/adam_constants.h"

namespace guidedrl {

FlatAdam::FlatAdam(torch::nn::Module& module, double learning_rate)
    : parameters_(module),
      exp_avg_(torch::zeros({parameters_.size()})),
      exp_avg_sq_(torch::zeros({parameters_.size()})),
      learning_rate_(learning_rate) {}

namespace {

// The pass is split over the threads only above this many parameters (a 256 × 256 layer's), about
// 0.1 ms of it here: it streams five buffers from L3.
constexpr int64_t kAdamGrain = 65'536;

struct AdamCoefficients {
  float beta1, beta2, rest1, rest2, epsilon, root_correction2, step_size;
};

// torch's lerp_(end, w): t + w (e - t) for w < 0.5, else e - (e - t)(1 - w), each fused.
template <bool kSmallWeight>
inline float lerp(float t, float e, float w) {
  return kSmallWeight ? std::fma(w, e - t, t) : std::fma(-(e - t), 1.0f - w, e);
}

// torch::optim::Adam::step's float arithmetic, fused into one pass over the whole buffer:
// m ← β1 m + (1 - β1) g, v ← β2 v + (1 - β2) g², p ← p - lr/(1 - β1ᵗ) · m / (√v/√(1 - β2ᵗ) + ε);
// then, with kAverage, target ← lerp(target, p, w).
template <bool kAverage, bool kSmallWeight>
inline void adam_loop(const AdamCoefficients& c, const float* __restrict g, float* __restrict m,
                      float* __restrict v, float* __restrict p, int64_t n, float* __restrict target,
                      float w) {
  for (int64_t i = 0; i < n; ++i) {
    m[i] = m[i] * c.beta1 + c.rest1 * g[i];
    v[i] = v[i] * c.beta2 + c.rest2 * (g[i] * g[i]);
    p[i] += c.step_size * m[i] / (std::sqrt(v[i]) / c.root_correction2 + c.epsilon);
    if (kAverage) target[i] = lerp<kSmallWeight>(target[i], p[i], w);
  }
}

// Cloned for AVX-512 and AVX2: the lerp's fused multiply-adds need the hardware instruction to be
// fast (the default clone calls fmaf, as exact but slow).
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void adam_pass(
    const AdamCoefficients& c, const float* g, float* m, float* v, float* p, int64_t n,
    float* target, float w) {
  if (target == nullptr) {
    adam_loop<false, true>(c, g, m, v, p, n, nullptr, w);
  } else if (w < 0.5f) {
    adam_loop<true, true>(c, g, m, v, p, n, target, w);
  } else {
    adam_loop<true, false>(c, g, m, v, p, n, target, w);
  }
}

}  // namespace

void FlatAdam::step() { run_step(nullptr, 0.0); }

void FlatAdam::step_and_average(FlatParameters& target, double tau) {
  target.bind();
  if (target.size() != parameters_.size()) {
    throw std::logic_error("FlatAdam::step_and_average: a target network of another size");
  }
  run_step(target.values().data_ptr<float>(), tau);
}

void FlatAdam::run_step(float* target, double tau) {
  parameters_.bind();
  ++steps_;
  const double bias_correction1 = 1.0 - std::pow(kAdamBeta1, static_cast<double>(steps_));
  const double bias_correction2 = 1.0 - std::pow(kAdamBeta2, static_cast<double>(steps_));
  const AdamCoefficients c{static_cast<float>(kAdamBeta1),
                           static_cast<float>(kAdamBeta2),
                           static_cast<float>(1.0 - kAdamBeta1),
                           static_cast<float>(1.0 - kAdamBeta2),
                           static_cast<float>(kAdamEpsilon),
                           static_cast<float>(std::sqrt(bias_correction2)),
                           static_cast<float>(-learning_rate_ / bias_correction1)};
  const float* g = parameters_.gradients().data_ptr<float>();
  float* m = exp_avg_.data_ptr<float>();
  float* v = exp_avg_sq_.data_ptr<float>();
  float* p = parameters_.values().data_ptr<float>();
  // Element by element, so the threads' shares give the bits of one pass over the buffer.
  at::parallel_for(0, parameters_.size(), kAdamGrain, [&](int64_t first, int64_t last) {
    adam_pass(c, g + first, m + first, v + first, p + first, last - first,
              target == nullptr ? nullptr : target + first, static_cast<float>(tau));
  });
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
