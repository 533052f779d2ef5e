#pragma once

#include "core/env.h"

namespace guidedrl {

// The true closed loop of a linear prior on the env's linearised plant, as it is applied: the force
// -K x[k] held over each control period. Returns
// {"eigenvalues": [[re, im], ...] (z-plane), "spectral_radius", "stable"}, or null when the env
// has no linearisation or the prior is not linear state feedback.
Json true_closed_loop(const Env& env, const Prior& prior);

}  // namespace guidedrl
