#include "policies/dual_variable.h"

#include <algorithm>
#include <cmath>

#include "policies/adam_learning_rate.h"

namespace guidedrl {

DualVariable::DualVariable(double initial, double learning_rate, std::optional<double> max)
    : log_value_(torch::full({}, std::log(initial), torch::requires_grad())),
      max_(max),
      optimizer_({log_value_}, torch::optim::AdamOptions(learning_rate)) {}

double DualVariable::value() const {
  const double x = std::exp(log_value());
  return max_ ? std::clamp(x, 0.0, *max_) : x;
}

double DualVariable::update(double signal) {
  const double loss = -log_value() * signal;
  // dJ/d(log x) = -signal: set directly, no graph needed for a scalar.
  log_value_.mutable_grad() = torch::full({}, -signal);
  optimizer_.step();
  return loss;
}

void DualVariable::set_learning_rate(double learning_rate) {
  guidedrl::set_learning_rate(optimizer_, learning_rate);
}

void DualVariable::save(torch::serialize::OutputArchive& archive) const {
  archive.write("log_value", log_value_);
  torch::serialize::OutputArchive adam;
  optimizer_.save(adam);
  archive.write("adam", adam);
}

void DualVariable::load(torch::serialize::InputArchive& archive) {
  torch::Tensor saved;
  archive.read("log_value", saved);
  {
    torch::NoGradGuard no_grad;
    log_value_.copy_(saved);
  }
  torch::serialize::InputArchive adam;
  archive.read("adam", adam);
  optimizer_.load(adam);
}

}  // namespace guidedrl
