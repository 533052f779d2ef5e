#pragma once

#include <Eigen/Dense>

namespace guidedrl {

// x[k+1] = A x[k] + B u[k] for x' = A x + B u with u held over each period (zero-order hold).
struct DiscreteTimeModel {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
};

// Exact ZOH discretisation: exp([[A, B], [0, 0]] period) = [[Ad, Bd], [0, I]]. Throws
// InputError unless the shapes agree and period > 0.
DiscreteTimeModel ZeroOrderHoldDiscretisation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                              double period);

// x' = A x + Bu u + Bg a(t) over one interval of length h, u held and a(t) = a0 + slope (t - t0):
// x(t0 + h) = Ad x(t0) + Bu_d u + Bg_d a0 + Bs_d slope, exactly.
struct SampledInputModel {
  Eigen::MatrixXd Ad, Bu, Bg, Bs;
};

// From exp(h [[A, Bu, Bg, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0]]) (the slope is the
// derivative of a, which is constant). Same checks as ZeroOrderHoldDiscretisation.
SampledInputModel SampledInputDiscretisation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                             const Eigen::VectorXd& Bg, double h);

}  // namespace guidedrl
