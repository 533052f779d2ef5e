#pragma once

#include <memory>
#include <optional>

#include "core/prior.h"

namespace guidedrl {

// The guided composition u = u_rl + α · fψ(state), saturated at the force limit. u_rl is the RL
// part as the agent produced it (already scaled to its range by the agent); the prior carries α.
// Both parts are reported, since they are observation signals and are plotted.
struct ControlSplit {
  double rl = 0.0;     // RL part (before the prior is added)
  double prior = 0.0;  // α · fψ(state)
  double total = 0.0;  // applied force, after saturation
};

class GuidedController {
 public:
  // prior may be null (no guidance); force_limit absent means unlimited.
  GuidedController(std::shared_ptr<const Prior> prior, std::optional<double> force_limit);

  // Single-force plants. prior_force(state) evaluates α·fψ on the measured state; compose() adds
  // it to the RL part (split so that an env evaluates the prior once per step).
  double prior_force(const double* state) const;
  ControlSplit compose(double rl, double prior) const;
  // Plants with `count` forces: forces[j] = α·fψ(state)_j (zeros without a prior). Such a plant
  // limits each force itself (its actuators differ); force_limit is then unused.
  void prior_forces(const double* state, double* forces, int count) const;
  const Prior* prior() const { return prior_.get(); }
  bool guided() const { return prior_ && !prior_->is_zero(); }

 private:
  std::shared_ptr<const Prior> prior_;
  std::optional<double> force_limit_;
};

}  // namespace guidedrl
