#pragma once

#include "envs/integrators.h"

namespace guidedrl {

// m x'' + c x' + k x + k3 x^3 = u - m ag(t), x relative to the ground.
struct DuffingParameters {
  double mass = 1.0;
  double damping = 0.4;
  double stiffness = 100.0;
  double cubic_stiffness = 1.0;

  // Restoring and damping force c x' + k x + k3 x^3.
  double internal_force(double x, double v) const {
    return damping * v + stiffness * x + cubic_stiffness * x * x * x;
  }
  // Absolute acceleration x'' + ag = (u - c x' - k x - k3 x^3) / m: what occupants feel.
  // (Multiplying by 1/m lets the compiler hoist the division out of the integrator's loop.)
  double absolute_acceleration(double x, double v, double u) const {
    return (u - internal_force(x, v)) * (1.0 / mass);
  }
  // Right-hand side for the state [x, x'] under force u and ground acceleration ag.
  void derivative(const OdeState<2>& y, double u, double ag, OdeState<2>& dy) const {
    dy[0] = y[1];
    dy[1] = absolute_acceleration(y[0], y[1], u) - ag;
  }
};

}  // namespace guidedrl
