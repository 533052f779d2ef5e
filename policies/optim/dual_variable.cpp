#include "policies/optim/dual_variable.h"

#include <algorithm>
#include <cmath>

#include "policies/optim/adam_constants.h"

namespace guidedrl {

namespace {

float read_float(torch::serialize::InputArchive& archive, const char* key) {
  torch::Tensor t;
  archive.read(key, t);
  return t.item<float>();
}

}  // namespace

DualVariable::DualVariable(double initial, double learning_rate, std::optional<double> max)
    : log_value_(static_cast<float>(std::log(initial))), max_(max), learning_rate_(learning_rate) {}

double DualVariable::value() const {
  const double x = std::exp(log_value());
  return max_ ? std::clamp(x, 0.0, *max_) : x;
}

double DualVariable::update(double signal) {
  const double loss = -log_value() * signal;
  // dJ/d(log x) = -signal. The step is torch::optim::Adam's on a float scalar: its add_ and
  // addcmul_ kernels fuse the multiply-add, its addcdiv_ does not.
  const float g = static_cast<float>(-signal);
  ++steps_;
  const double bias_correction1 = 1.0 - std::pow(kAdamBeta1, static_cast<double>(steps_));
  const double bias_correction2 = 1.0 - std::pow(kAdamBeta2, static_cast<double>(steps_));
  exp_avg_ =
      std::fma(static_cast<float>(1.0 - kAdamBeta1), g, exp_avg_ * static_cast<float>(kAdamBeta1));
  exp_avg_sq_ = std::fma(static_cast<float>(1.0 - kAdamBeta2) * g, g,
                         exp_avg_sq_ * static_cast<float>(kAdamBeta2));
  const float denominator =
      std::sqrt(exp_avg_sq_) / static_cast<float>(std::sqrt(bias_correction2)) +
      static_cast<float>(kAdamEpsilon);
  log_value_ += static_cast<float>(-learning_rate_ / bias_correction1) * exp_avg_ / denominator;
  return loss;
}

void DualVariable::save(torch::serialize::OutputArchive& archive) const {
  archive.write("log_value", torch::tensor(log_value_));
  archive.write("exp_avg", torch::tensor(exp_avg_));
  archive.write("exp_avg_sq", torch::tensor(exp_avg_sq_));
  archive.write("steps", torch::tensor(steps_));
  archive.write("learning_rate", torch::tensor(learning_rate_, torch::kDouble));
}

void DualVariable::load(torch::serialize::InputArchive& archive) {
  log_value_ = read_float(archive, "log_value");
  torch::Tensor exp_avg;
  if (!archive.try_read("exp_avg", exp_avg)) {
    load_torch_adam(archive);
    return;
  }
  exp_avg_ = exp_avg.item<float>();
  exp_avg_sq_ = read_float(archive, "exp_avg_sq");
  torch::Tensor steps, learning_rate;
  archive.read("steps", steps);
  archive.read("learning_rate", learning_rate);
  steps_ = steps.item<int64_t>();
  learning_rate_ = learning_rate.item<double>();
}

void DualVariable::load_torch_adam(torch::serialize::InputArchive& archive) {
  // Checkpoints written before the scalar Adam (revisions up to fb7450c) hold torch's optimiser:
  // load it onto a stand-in parameter and take over its moments and step count. The learning
  // rate stays the constructed one, as it did then (the agents set it before every update).
  torch::serialize::InputArchive saved;
  archive.read("adam", saved);
  torch::Tensor parameter = torch::zeros({}, torch::requires_grad());
  torch::optim::Adam adam({parameter});
  adam.load(saved);
  exp_avg_ = exp_avg_sq_ = 0.0f;
  steps_ = 0;
  const auto found = adam.state().find(c10::guts::to_string(parameter.unsafeGetTensorImpl()));
  if (found == adam.state().end()) return;  // saved before its first step
  const auto& state = static_cast<const torch::optim::AdamParamState&>(*found->second);
  exp_avg_ = state.exp_avg().item<float>();
  exp_avg_sq_ = state.exp_avg_sq().item<float>();
  steps_ = state.step();
}

}  // namespace guidedrl
