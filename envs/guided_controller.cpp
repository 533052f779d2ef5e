#include "envs/guided_controller.h"

#include <algorithm>

namespace guidedrl {

GuidedController::GuidedController(std::shared_ptr<const Prior> prior,
                                   std::optional<double> force_limit)
    : prior_(std::move(prior)), force_limit_(force_limit) {}

double GuidedController::prior_force(const double* state) const {
  if (!prior_) return 0.0;
  double force = 0.0;
  prior_->act(state, &force);
  return force;
}

void GuidedController::prior_forces(const double* state, double* forces, int count) const {
  std::fill(forces, forces + count, 0.0);
  if (prior_) prior_->act(state, forces);
}

ControlSplit GuidedController::compose(double rl, double prior) const {
  ControlSplit split;
  split.rl = rl;
  split.prior = prior;
  split.total = split.rl + split.prior;
  if (force_limit_) split.total = std::clamp(split.total, -*force_limit_, *force_limit_);
  return split;
}

}  // namespace guidedrl
