#include "core/state_space.h"

#include <fmt/format.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/error.h"

namespace guidedrl {

namespace {

using Eigen::MatrixXd;

std::string shape(const MatrixXd& M) { return fmt::format("{}x{}", M.rows(), M.cols()); }

void check_discretisation(const MatrixXd& A, const MatrixXd& B, double period) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n || B.rows() != n) {
    throw InputError(
        fmt::format("ZOH discretisation: A is {}, B is {}; expected A square and B "
                    "with as many rows",
                    shape(A), shape(B)));
  }
  if (!(std::isfinite(period) && period > 0.0)) {
    throw InputError(fmt::format("ZOH discretisation: period = {}; expected a number > 0", period));
  }
}

}  // namespace

DiscreteTimeModel ZeroOrderHoldDiscretisation(const MatrixXd& A, const MatrixXd& B, double period) {
  check_discretisation(A, B, period);
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd augmented = MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = A * period;
  augmented.topRightCorner(n, m) = B * period;
  const MatrixXd exponential = augmented.exp();
  return {exponential.topLeftCorner(n, n), exponential.topRightCorner(n, m)};
}

SampledInputModel SampledInputDiscretisation(const MatrixXd& A, const MatrixXd& Bu,
                                             const Eigen::VectorXd& Bg, double h) {
  check_discretisation(A, Bu, h);
  check_discretisation(A, Bg, h);
  const Eigen::Index n = A.rows(), m = Bu.cols(), size = n + m + 2;
  MatrixXd augmented = MatrixXd::Zero(size, size);
  augmented.topLeftCorner(n, n) = A * h;
  augmented.block(0, n, n, m) = Bu * h;
  augmented.block(0, n + m, n, 1) = Bg * h;
  augmented(n + m, n + m + 1) = h;
  const MatrixXd e = augmented.exp();
  return {e.topLeftCorner(n, n), e.block(0, n, n, m), e.block(0, n + m, n, 1),
          e.block(0, n + m + 1, n, 1)};
}

}  // namespace guidedrl
