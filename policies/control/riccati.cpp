#include "policies/control/riccati.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <optional>

namespace guidedrl {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Complex = std::complex<double>;

enum class Time { kContinuous, kDiscrete };

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
constexpr int kMaxRefinementSteps = 50;

std::string show(const MatrixXd& M) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out += i ? ", [" : "[";
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      out += fmt::format("{}{:.6g}", j ? ", " : "", M(i, j));
    }
    out += "]";
  }
  return out + "]";
}

std::string show(Complex z) {
  return z.imag() == 0.0 ? fmt::format("{:.6g}", z.real())
                         : fmt::format("{:.6g}{:+.6g}i", z.real(), z.imag());
}

std::string shape(const MatrixXd& M) { return fmt::format("{}x{}", M.rows(), M.cols()); }

MatrixXd symmetric_part(const MatrixXd& M) { return 0.5 * (M + M.transpose()); }

// Symmetric within rounding of its largest entry.
bool is_symmetric(const MatrixXd& M) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  return (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e3 * kEpsilon * scale;
}

double smallest_eigenvalue(const MatrixXd& symmetric) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(symmetric, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

// A mode that a stabilising feedback must move (and so must reach and see): Re λ >= 0 in
// continuous time, |λ| >= 1 in discrete time, with a margin for the rounding of λ.
bool needs_control(Complex lambda, Time time) {
  const double margin = 1e-9 * std::max(1.0, std::abs(lambda));
  return time == Time::kContinuous ? lambda.real() > -margin : std::abs(lambda) > 1.0 - margin;
}

// PBH test: the mode of eigenvalue λ of A is reachable through `coupling` (n rows) when
// [A - λI, coupling] has full row rank n.
bool reaches_mode(const MatrixXd& A, const MatrixXd& coupling, Complex lambda) {
  const Eigen::Index n = A.rows();
  MatrixXcd pencil(n, n + coupling.cols());
  pencil << A.cast<Complex>() - lambda * MatrixXcd::Identity(n, n), coupling.cast<Complex>();
  const double scale = std::max({1.0, A.norm(), coupling.norm()});
  const double smallest = Eigen::JacobiSVD<MatrixXcd>(pencil).singularValues()(n - 1);
  return smallest > std::sqrt(kEpsilon) * scale;
}

// The first eigenvalue of A that needs control but is not reached by `coupling`, if any.
std::optional<Complex> unreached_mode(const MatrixXd& A, const MatrixXd& coupling, Time time) {
  const VectorXcd eigenvalues = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (needs_control(eigenvalues(i), time) && !reaches_mode(A, coupling, eigenvalues(i))) {
      return eigenvalues(i);
    }
  }
  return std::nullopt;
}

void validate(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
              Time time) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n == 0 || A.cols() != n) {
    throw RiccatiInputError("A", show(A),
                            "is " + shape(A) + "; expected a non-empty square matrix");
  }
  if (B.rows() != n || m == 0) {
    throw RiccatiInputError(
        "B", show(B),
        fmt::format("is {}; expected {} rows (as A) and at least one column", shape(B), n));
  }
  if (Q.rows() != n || Q.cols() != n) {
    throw RiccatiInputError("Q", show(Q),
                            fmt::format("is {}; expected {}x{} (as A)", shape(Q), n, n));
  }
  if (R.rows() != m || R.cols() != m) {
    throw RiccatiInputError(
        "R", show(R),
        fmt::format("is {}; expected {}x{} (one row per column of B)", shape(R), m, m));
  }
  const auto require_finite = [](const char* name, const MatrixXd& M) {
    if (!M.allFinite()) throw RiccatiInputError(name, show(M), "has a non-finite entry");
  };
  require_finite("A", A);
  require_finite("B", B);
  require_finite("Q", Q);
  require_finite("R", R);
  if (!is_symmetric(R)) {
    throw RiccatiInputError("R", show(R),
                            "is not symmetric; expected a symmetric positive "
                            "definite matrix");
  }
  const double r_min = smallest_eigenvalue(symmetric_part(R));
  if (!(r_min > 1e2 * kEpsilon * R.cwiseAbs().maxCoeff())) {
    throw RiccatiInputError("R", show(R),
                            fmt::format("is not positive definite (smallest eigenvalue {:.6g}); "
                                        "expected a symmetric positive definite matrix",
                                        r_min));
  }
  if (!is_symmetric(Q)) {
    throw RiccatiInputError("Q", show(Q),
                            "is not symmetric; expected a symmetric positive "
                            "semidefinite matrix");
  }
  const double q_min = smallest_eigenvalue(symmetric_part(Q));
  if (q_min < -1e2 * kEpsilon * std::max(1.0, Q.cwiseAbs().maxCoeff())) {
    throw RiccatiInputError(
        "Q", show(Q),
        fmt::format("is not positive semidefinite (smallest eigenvalue {:.6g}); "
                    "expected a symmetric matrix with eigenvalues >= 0",
                    q_min));
  }
  const char* region = time == Time::kContinuous ? "Re >= 0" : "|z| >= 1";
  if (auto lambda = unreached_mode(A, B, time)) {
    throw RiccatiInputError(
        "(A, B)", "(" + show(A) + ", " + show(B) + ")",
        fmt::format("not stabilisable: the mode of A with eigenvalue {} ({}) is not reachable "
                    "from B (PBH test)",
                    show(*lambda), region));
  }
  // A mode is seen by Q^1/2 exactly when it is seen by Q; Q^1/2 keeps the rank test well scaled.
  const Eigen::SelfAdjointEigenSolver<MatrixXd> q_eigen(symmetric_part(Q));
  const MatrixXd q_root = q_eigen.eigenvectors() *
                          q_eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                          q_eigen.eigenvectors().transpose();
  if (auto lambda = unreached_mode(A.transpose(), q_root, time)) {
    throw RiccatiInputError(
        "(Q^1/2, A)", "(" + show(q_root) + ", " + show(A) + ")",
        fmt::format("not detectable: the mode of A with eigenvalue {} ({}) is not weighted by Q "
                    "(PBH test)",
                    show(*lambda), region));
  }
}

// X with Fᵀ X + X F + C = 0 (continuous) or Fᵀ X F - X + C = 0 (discrete), by Bartels-Stewart
// on the complex Schur form F = U T Uᴴ: column j of Y = Uᴴ X U solves a lower-triangular system,
//   continuous: (Tᴴ + T_jj I) Y_j = -C̃_j - Σ_{l<j} Y_l T_lj,
//   discrete:   (T_jj Tᴴ - I) Y_j = -C̃_j - Tᴴ Σ_{l<j} Y_l T_lj.
MatrixXd solve_lyapunov(const MatrixXd& F, const MatrixXd& C, Time time) {
  const Eigen::ComplexSchur<MatrixXd> schur(F);
  const MatrixXcd& U = schur.matrixU();
  const MatrixXcd& T = schur.matrixT();
  const MatrixXcd T_adjoint = T.adjoint();
  const MatrixXcd rhs = -(U.adjoint() * C * U);
  const Eigen::Index n = F.rows();
  const MatrixXcd I = MatrixXcd::Identity(n, n);
  MatrixXcd Y(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const VectorXcd earlier = Y.leftCols(j) * T.col(j).head(j);
    if (time == Time::kContinuous) {
      const MatrixXcd shifted = T_adjoint + T(j, j) * I;
      Y.col(j) = shifted.triangularView<Eigen::Lower>().solve(rhs.col(j) - earlier);
    } else {
      const MatrixXcd shifted = T(j, j) * T_adjoint - I;
      Y.col(j) = shifted.triangularView<Eigen::Lower>().solve(rhs.col(j) - T_adjoint * earlier);
    }
  }
  return symmetric_part((U * Y * U.adjoint()).real());
}

// One Riccati equation: its residual and its gain at a given P.
struct RiccatiProblem {
  Time time;
  const MatrixXd& A;
  const MatrixXd& B;
  const MatrixXd& Q;
  std::function<MatrixXd(const MatrixXd& P)> residual;
  std::function<MatrixXd(const MatrixXd& P)> gain;

  double relative_residual(const MatrixXd& P) const {
    return residual(P).norm() / std::max(1.0, Q.norm());
  }
};

// Newton steps (Kleinman for the CARE, Hewer for the DARE) while they reduce the residual. In
// correction form, ΔP solves the Lyapunov equation of the closed loop A - B K(P) with the
// residual at P as its constant term, which stays accurate near the solution.
AlgebraicRiccatiSolution refine(const RiccatiProblem& problem, MatrixXd P) {
  double best = problem.relative_residual(P);
  for (int step = 0; step < kMaxRefinementSteps && best > 0.0; ++step) {
    const MatrixXd closed_loop = problem.A - problem.B * problem.gain(P);
    const MatrixXd next =
        symmetric_part(P + solve_lyapunov(closed_loop, problem.residual(P), problem.time));
    const double next_residual = problem.relative_residual(next);
    if (!(next_residual < best)) break;
    P = next;
    best = next_residual;
  }
  AlgebraicRiccatiSolution solution;
  solution.K = problem.gain(P);
  solution.P = std::move(P);
  solution.residual = best;
  solution.closed_loop_eigenvalues = sorted_eigenvalues(problem.A - problem.B * solution.K);
  return solution;
}

void require_stabilising(const AlgebraicRiccatiSolution& solution, const RiccatiProblem& problem) {
  for (Eigen::Index i = 0; i < solution.closed_loop_eigenvalues.size(); ++i) {
    if (needs_control(solution.closed_loop_eigenvalues(i), problem.time)) {
      throw RiccatiInputError(
          "(A, B, Q, R)", "(" + show(problem.A) + ", " + show(problem.B) + ", ...)",
          fmt::format("no stabilising solution found (closed-loop eigenvalue {}, residual "
                      "{:.3g}); the problem is too close to unstabilisable or undetectable",
                      show(solution.closed_loop_eigenvalues(i)), solution.residual));
    }
  }
}

// sign(H) by the scaled Newton iteration Z <- (Z / c + c Z⁻¹) / 2, c = |det Z|^(1/N) (Byers).
// Scaling speeds up the early steps; it is dropped near convergence, where it would slow it.
MatrixXd matrix_sign(MatrixXd Z) {
  const double dimension = static_cast<double>(Z.rows());
  bool scaled = true;
  for (int step = 0; step < 100; ++step) {
    const Eigen::PartialPivLU<MatrixXd> lu(Z);
    const double log_det = lu.matrixLU().diagonal().cwiseAbs().array().log().sum();
    const double c = scaled ? std::exp(log_det / dimension) : 1.0;
    const MatrixXd next = 0.5 * (Z / c + c * lu.inverse());
    const double change = (next - Z).lpNorm<1>() / next.lpNorm<1>();
    Z = next;
    if (change < 1e-2) scaled = false;
    if (change < 1e3 * kEpsilon) return Z;
  }
  return Z;  // the refinement and the stability check judge what it is worth
}

}  // namespace

Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::VectorXcd values = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  std::sort(values.data(), values.data() + values.size(), [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return values;
}

AlgebraicRiccatiSolution ContinuousAlgebraicRiccatiEquation(const MatrixXd& A, const MatrixXd& B,
                                                            const MatrixXd& Q, const MatrixXd& R) {
  validate(A, B, Q, R, Time::kContinuous);
  const Eigen::Index n = A.rows();
  const Eigen::LLT<MatrixXd> r_factor(symmetric_part(R));
  const MatrixXd G = symmetric_part(B * r_factor.solve(B.transpose()));

  const auto residual = [&](const MatrixXd& P) {
    return MatrixXd(A.transpose() * P + P * A - P * G * P + Q);
  };
  const auto gain = [&](const MatrixXd& P) { return MatrixXd(r_factor.solve(B.transpose() * P)); };
  const RiccatiProblem problem{Time::kContinuous, A, B, Q, residual, gain};

  // The stable invariant subspace [I; P] of H is the kernel of sign(H) + I.
  MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  const MatrixXd W = matrix_sign(H);
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << W.topRightCorner(n, n), W.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << W.topLeftCorner(n, n) + MatrixXd::Identity(n, n), W.bottomLeftCorner(n, n);
  const MatrixXd P0 = symmetric_part(lhs.colPivHouseholderQr().solve(-rhs));

  AlgebraicRiccatiSolution solution = refine(problem, P0);
  require_stabilising(solution, problem);
  return solution;
}

AlgebraicRiccatiSolution DiscreteAlgebraicRiccatiEquation(const MatrixXd& A, const MatrixXd& B,
                                                          const MatrixXd& Q, const MatrixXd& R) {
  validate(A, B, Q, R, Time::kDiscrete);
  const Eigen::Index n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);

  const auto residual = [&](const MatrixXd& P) {
    const MatrixXd BtPA = B.transpose() * P * A;
    const MatrixXd inner = R + B.transpose() * P * B;
    return MatrixXd(A.transpose() * P * A - BtPA.transpose() * inner.ldlt().solve(BtPA) + Q - P);
  };
  const auto gain = [&](const MatrixXd& P) {
    const MatrixXd BtP = B.transpose() * P;
    return MatrixXd((R + BtP * B).ldlt().solve(BtP * A));
  };
  const RiccatiProblem problem{Time::kDiscrete, A, B, Q, residual, gain};

  // Structure-preserving doubling (Chu, Fan, Lin 2005): H_k -> P quadratically.
  MatrixXd Ak = A;
  MatrixXd Gk = symmetric_part(B * symmetric_part(R).llt().solve(B.transpose()));
  MatrixXd Hk = Q;
  for (int step = 0; step < 100; ++step) {
    const Eigen::PartialPivLU<MatrixXd> lu(I + Gk * Hk);
    const MatrixXd solved_A = lu.solve(Ak);
    const MatrixXd next_H = symmetric_part(Hk + Ak.transpose() * Hk * solved_A);
    Gk = symmetric_part(Gk + Ak * lu.solve(Gk) * Ak.transpose());
    Ak = Ak * solved_A;
    const double change = (next_H - Hk).norm() / std::max(1.0, next_H.norm());
    Hk = next_H;
    if (change < 1e2 * kEpsilon) break;
  }

  AlgebraicRiccatiSolution solution = refine(problem, Hk);
  require_stabilising(solution, problem);
  return solution;
}

}  // namespace guidedrl
