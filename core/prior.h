#pragma once

#include <memory>
#include <vector>

#include "core/config.h"
#include "core/registry.h"

namespace guidedrl {

// What a prior may know about the plant it will control: the sizes of the measured state and of
// the force, and the control period (for a digital design).
struct PriorContext {
  int state_dim = 2;  // measured state: [q; q'] for a plant of state_dim / 2 degrees of freedom
  int force_dim = 1;
  double control_period = 0.02;
  // Column j: force j's share on each degree of freedom (state_dim / 2 x force_dim, row-major),
  // which a design on a model of the plant needs to place the forces.
  std::vector<double> force_influence = {1.0};
};

// A fixed controller fψ that guides learning: force = α · fψ(state). The weight α is part of the
// prior (`prior.alpha`), so act() returns the force that is actually added to the RL part.
class Prior {
 public:
  virtual ~Prior() = default;

  // state: state_dim values; force: force_dim values (written).
  virtual void act(const double* state, double* force) const = 0;
  virtual double alpha() const = 0;
  // True for the zero prior: the plant's observation then carries no prior column.
  virtual bool is_zero() const { return false; }
  // Design facts to report (gain, residual, ...), as JSON.
  virtual Json describe() const { return Json::object(); }
  // K (force_dim x state_dim, row-major, α included) when the prior is the linear state feedback
  // force = -K state; empty otherwise.
  virtual std::vector<double> linear_gain() const { return {}; }
};

using PriorRegistry = Registry<Prior, const PriorContext&>;

// Builds the prior of a config block by its "type".
inline std::unique_ptr<Prior> make_prior(ConfigReader& block, const PriorContext& context) {
  return PriorRegistry::instance().build(block, context);
}

}  // namespace guidedrl
