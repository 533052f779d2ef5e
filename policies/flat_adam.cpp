#include "policies/flat_adam.h"

#include <cmath>

namespace guidedrl {

FlatAdam::FlatAdam(torch::nn::Module& module, double learning_rate)
    : parameters_(module),
      exp_avg_(torch::zeros({parameters_.size()})),
      exp_avg_sq_(torch::zeros({parameters_.size()})),
      denominator_(torch::empty({parameters_.size()})),
      learning_rate_(learning_rate) {}

void FlatAdam::zero_grad() {
  parameters_.bind();
  parameters_.gradients().zero_();
}

void FlatAdam::step() {
  torch::NoGradGuard no_grad;
  parameters_.bind();
  ++steps_;
  // torch::optim::Adam::step's operations, each once over the whole buffer (vectorised kernels,
  // no temporaries) instead of once per parameter tensor.
  const double bias_correction1 = 1.0 - std::pow(kBeta1, static_cast<double>(steps_));
  const double bias_correction2 = 1.0 - std::pow(kBeta2, static_cast<double>(steps_));
  const torch::Tensor& g = parameters_.gradients();
  exp_avg_.mul_(kBeta1).add_(g, 1.0 - kBeta1);
  exp_avg_sq_.mul_(kBeta2).addcmul_(g, g, 1.0 - kBeta2);
  torch::sqrt_out(denominator_, exp_avg_sq_);
  denominator_.div_(std::sqrt(bias_correction2)).add_(kEpsilon);
  parameters_.values().addcdiv_(exp_avg_, denominator_, -learning_rate_ / bias_correction1);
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
