#pragma once

#include <Eigen/Dense>
#include <string>

#include "core/error.h"
#include "core/state_space.h"

namespace guidedrl {

// Input for which a Riccati equation has no unique stabilising solution. The message is
// "ARGUMENT = VALUE: REASON"; `argument` ("A", "B", "Q", "R", "(A, B)", "(Q^1/2, A)") and
// `reason` are kept apart so that a caller can re-attach the reason to the config key the
// argument came from.
class RiccatiInputError : public InputError {
 public:
  RiccatiInputError(const std::string& argument, const std::string& value,
                    const std::string& reason)
      : InputError(argument + " = " + value + ": " + reason), argument(argument), reason(reason) {}

  std::string argument;
  std::string reason;
};

// The stabilising solution P >= 0 of an algebraic Riccati equation and its state feedback
// u = -K x.
struct AlgebraicRiccatiSolution {
  Eigen::MatrixXd P;
  Eigen::MatrixXd K;
  // ||Riccati residual(P)||_F / max(1, ||Q||_F), after refinement.
  double residual = 0.0;
  // Eigenvalues of A - B K (s-plane for the CARE, z-plane for the DARE), sorted.
  Eigen::VectorXcd closed_loop_eigenvalues;
};

// Aᵀ P + P A - P B R⁻¹ Bᵀ P + Q = 0, K = R⁻¹ Bᵀ P. Solved with the matrix sign function of the
// Hamiltonian (determinant scaling), then Newton-Kleinman steps until the residual stops
// improving. Throws RiccatiInputError unless R > 0, Q = Qᵀ >= 0, (A, B) is stabilisable and
// (Q^1/2, A) is detectable.
AlgebraicRiccatiSolution ContinuousAlgebraicRiccatiEquation(const Eigen::MatrixXd& A,
                                                            const Eigen::MatrixXd& B,
                                                            const Eigen::MatrixXd& Q,
                                                            const Eigen::MatrixXd& R);

// P = Aᵀ P A - Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A + Q, K = (R + Bᵀ P B)⁻¹ Bᵀ P A. Solved with the
// structure-preserving doubling algorithm, then Newton (Hewer) steps until the residual stops
// improving. Same preconditions as the CARE, with stability meaning |z| < 1.
AlgebraicRiccatiSolution DiscreteAlgebraicRiccatiEquation(const Eigen::MatrixXd& A,
                                                          const Eigen::MatrixXd& B,
                                                          const Eigen::MatrixXd& Q,
                                                          const Eigen::MatrixXd& R);

// Eigenvalues sorted by real, then imaginary part, so that reports are reproducible.
Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& M);

}  // namespace guidedrl
