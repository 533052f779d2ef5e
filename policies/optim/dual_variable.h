#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <optional>

namespace guidedrl {

// A positive scalar x = exp(log x), optionally clipped to [0, max], tuned by Adam on
// J = -log x · sg(signal): a positive signal raises it. LAC's multiplier λ (signal = Lyapunov
// decrease Δ) and the entropy weight β_H (signal = mean log π + H̄) are both of this kind.
// Plain scalar arithmetic, rounded as torch::optim::Adam rounds a 0-dim float tensor (tests hold
// it to that bit for bit): a dozen tensor operations per step would cost more than the step.
class DualVariable {
 public:
  DualVariable(double initial, double learning_rate, std::optional<double> max = std::nullopt);

  // clip(exp(log x), 0, max): the value the losses use.
  double value() const;
  double log_value() const { return log_value_; }
  // One Adam step on J; returns J.
  double update(double signal);
  void set_learning_rate(double learning_rate) { learning_rate_ = learning_rate; }

  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  void load_torch_adam(torch::serialize::InputArchive& archive);

  float log_value_;
  std::optional<double> max_;
  double learning_rate_;
  float exp_avg_ = 0.0f, exp_avg_sq_ = 0.0f;
  int64_t steps_ = 0;
};

}  // namespace guidedrl
