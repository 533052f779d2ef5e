#pragma once

#include <torch/torch.h>

#include <optional>

namespace guidedrl {

// A positive scalar x = exp(log x), optionally clipped to [0, max], tuned by Adam on
// J = -log x · sg(signal): a positive signal raises it. LAC's multiplier λ (signal = Lyapunov
// decrease Δ) and the entropy weight β_H (signal = mean log π + H̄) are both of this kind.
class DualVariable {
 public:
  DualVariable(double initial, double learning_rate, std::optional<double> max = std::nullopt);

  // clip(exp(log x), 0, max): the value the losses use.
  double value() const;
  double log_value() const { return log_value_.item<double>(); }
  // One Adam step on J; returns J.
  double update(double signal);
  void set_learning_rate(double learning_rate);

  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  torch::Tensor log_value_;
  std::optional<double> max_;
  torch::optim::Adam optimizer_;
};

}  // namespace guidedrl
