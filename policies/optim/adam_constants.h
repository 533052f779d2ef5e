#pragma once

namespace guidedrl {

// torch.optim.Adam's defaults, which FlatAdam and DualVariable both reproduce.
inline constexpr double kAdamBeta1 = 0.9, kAdamBeta2 = 0.999, kAdamEpsilon = 1e-8;

}  // namespace guidedrl
