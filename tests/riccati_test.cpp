#include "policies/control/riccati.h"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

using namespace guidedrl;
using Eigen::MatrixXd;

namespace {

MatrixXd matrix(std::initializer_list<std::initializer_list<double>> rows) {
  MatrixXd M(rows.size(), rows.begin()->size());
  Eigen::Index i = 0;
  for (const auto& row : rows) {
    Eigen::Index j = 0;
    for (double v : row) M(i, j++) = v;
    ++i;
  }
  return M;
}

// The paper's assumed model m = 1.6, c = -0.5, k = 181 (open-loop unstable).
const MatrixXd kPaperA = matrix({{0.0, 1.0}, {-181.0 / 1.6, 0.5 / 1.6}});
const MatrixXd kPaperB = matrix({{0.0}, {1.0 / 1.6}});

MatrixXd random_matrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) M(i, j) = normal(rng);
  }
  return M;
}

double relative_difference(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

bool all_stable(const Eigen::VectorXcd& eigenvalues, bool discrete) {
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (discrete ? std::abs(eigenvalues(i)) >= 1.0 : eigenvalues(i).real() >= 0.0) return false;
  }
  return true;
}

// The message of the RiccatiInputError that `f` throws, with its argument.
std::pair<std::string, std::string> rejection(const std::function<void()>& f) {
  try {
    f();
  } catch (const RiccatiInputError& e) {
    return {e.argument, e.what()};
  }
  return {"", "(accepted)"};
}

// P[k+1] = Aᵀ P A - Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A + Q from P = Q, until it stops changing.
MatrixXd iterate_riccati_difference_equation(const MatrixXd& A, const MatrixXd& B,
                                             const MatrixXd& Q, const MatrixXd& R) {
  MatrixXd P = Q;
  for (int k = 0; k < 1000000; ++k) {
    const MatrixXd BtPA = B.transpose() * P * A;
    const MatrixXd next =
        A.transpose() * P * A - BtPA.transpose() * (R + B.transpose() * P * B).inverse() * BtPA + Q;
    const double change = (next - P).norm() / next.norm();
    P = 0.5 * (next + next.transpose());
    if (change < 1e-14) break;
  }
  return P;
}

}  // namespace

TEST_CASE("scalar CARE matches the closed form, stable and unstable a") {
  for (const auto& [a, b, q, r] : std::vector<std::array<double, 4>>{{-1.0, 1.0, 1.0, 1.0},
                                                                     {3.0, 0.5, 2.0, 0.1},
                                                                     {0.0, 2.0, 5.0, 0.01},
                                                                     {20.0, 1.0, 1e-3, 4.0}}) {
    CAPTURE(a, b, q, r);
    const double expected = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
    const auto solution = ContinuousAlgebraicRiccatiEquation(
        MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Constant(1, 1, q),
        MatrixXd::Constant(1, 1, r));
    CHECK(solution.P(0, 0) == Approx(expected).epsilon(1e-12));
    CHECK(solution.K(0, 0) == Approx(b * expected / r).epsilon(1e-12));
    // a - b K = -sqrt(a² + b² q / r)
    CHECK(solution.closed_loop_eigenvalues(0).real() ==
          Approx(-std::sqrt(a * a + b * b * q / r)).epsilon(1e-12));
    CHECK(solution.residual <= 1e-12);
  }
}

TEST_CASE("CARE on the paper's assumed model gives the released gain K = [106.6, 21.5]") {
  // Scaling Q and R together leaves K unchanged.
  for (const auto& [q1, q2, r] :
       std::vector<std::array<double, 3>>{{500.0, 1.0, 0.01}, {5e4, 100.0, 1.0}}) {
    CAPTURE(q1, q2, r);
    const auto solution = ContinuousAlgebraicRiccatiEquation(
        kPaperA, kPaperB, Eigen::Vector2d(q1, q2).asDiagonal().toDenseMatrix(),
        MatrixXd::Constant(1, 1, r));
    CHECK(solution.K(0, 0) == Approx(106.6).epsilon(1e-3));
    CHECK(solution.K(0, 1) == Approx(21.5).epsilon(1e-3));
    CHECK(solution.residual <= 1e-8);
    CHECK(all_stable(solution.closed_loop_eigenvalues, false));
    CHECK((solution.P - solution.P.transpose()).norm() == 0.0);
  }
}

TEST_CASE("CARE solves a random stabilisable 4x4 problem with two inputs to a small residual") {
  std::mt19937 rng(7);
  const MatrixXd A = random_matrix(rng, 4, 4) + 0.5 * MatrixXd::Identity(4, 4);
  const MatrixXd B = random_matrix(rng, 4, 2);
  const MatrixXd C = random_matrix(rng, 2, 4);  // Q = CᵀC is singular: rank 2
  const MatrixXd R = matrix({{2.0, 0.5}, {0.5, 1.0}});
  REQUIRE_FALSE(all_stable(Eigen::EigenSolver<MatrixXd>(A).eigenvalues(), false));

  const auto solution = ContinuousAlgebraicRiccatiEquation(A, B, C.transpose() * C, R);
  CHECK(solution.residual <= 1e-8);
  CHECK(all_stable(solution.closed_loop_eigenvalues, false));
  CHECK(Eigen::SelfAdjointEigenSolver<MatrixXd>(solution.P).eigenvalues().minCoeff() > 0.0);
  CHECK(relative_difference(solution.K, R.inverse() * B.transpose() * solution.P) < 1e-12);
}

TEST_CASE("DARE matches the Riccati difference equation iterated to convergence") {
  std::mt19937 rng(11);
  const DiscreteTimeModel paper = ZeroOrderHoldDiscretisation(kPaperA, kPaperB, 0.02);
  const MatrixXd C = random_matrix(rng, 1, 3);
  const std::vector<std::array<MatrixXd, 4>> cases = {
      {paper.A, paper.B, matrix({{500.0, 0.0}, {0.0, 1.0}}), MatrixXd::Constant(1, 1, 0.01)},
      {0.8 * random_matrix(rng, 3, 3), random_matrix(rng, 3, 2), C.transpose() * C,
       MatrixXd::Identity(2, 2)}};
  for (const auto& [A, B, Q, R] : cases) {
    const auto solution = DiscreteAlgebraicRiccatiEquation(A, B, Q, R);
    const MatrixXd reference = iterate_riccati_difference_equation(A, B, Q, R);
    CHECK(relative_difference(solution.P, reference) < 1e-9);
    CHECK(solution.residual <= 1e-8);
    CHECK(all_stable(solution.closed_loop_eigenvalues, true));
    const MatrixXd BtP = B.transpose() * solution.P;
    CHECK(relative_difference(solution.K, (R + BtP * B).inverse() * BtP * A) < 1e-12);
  }
}

TEST_CASE("ZOH discretisation is exact for a scalar system and the double integrator") {
  const double a = -3.0, b = 2.0, dt = 0.1;
  const auto scalar =
      ZeroOrderHoldDiscretisation(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), dt);
  CHECK(scalar.A(0, 0) == Approx(std::exp(a * dt)).epsilon(1e-14));
  CHECK(scalar.B(0, 0) == Approx(b * (std::exp(a * dt) - 1.0) / a).epsilon(1e-14));

  const auto integrator =
      ZeroOrderHoldDiscretisation(matrix({{0.0, 1.0}, {0.0, 0.0}}), matrix({{0.0}, {1.0}}), dt);
  CHECK(relative_difference(integrator.A, matrix({{1.0, dt}, {0.0, 1.0}})) < 1e-15);
  CHECK(relative_difference(integrator.B, matrix({{dt * dt / 2.0}, {dt}})) < 1e-15);

  CHECK_THROWS_WITH(ZeroOrderHoldDiscretisation(kPaperA, kPaperB, 0.0),
                    "ZOH discretisation: period = 0; expected a number > 0");
}

TEST_CASE("the discrete design approaches the continuous gain as the period shrinks") {
  const MatrixXd Q = matrix({{500.0, 0.0}, {0.0, 1.0}});
  const MatrixXd R = MatrixXd::Constant(1, 1, 0.01);
  const MatrixXd continuous = ContinuousAlgebraicRiccatiEquation(kPaperA, kPaperB, Q, R).K;
  std::vector<double> errors;
  for (double dt : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const auto zoh = ZeroOrderHoldDiscretisation(kPaperA, kPaperB, dt);
    const auto discrete = DiscreteAlgebraicRiccatiEquation(zoh.A, zoh.B, Q, R);
    CHECK(discrete.residual <= 1e-8);
    errors.push_back(relative_difference(discrete.K, continuous));
  }
  CAPTURE(errors);
  // First order in dt: each tenfold smaller period divides the gap by about ten.
  for (size_t i = 1; i < errors.size(); ++i) CHECK(errors[i] < 0.15 * errors[i - 1]);
  CHECK(errors.back() < 1e-3);
}

TEST_CASE("Riccati inputs without a stabilising solution are rejected, each with its reason") {
  const MatrixXd I = MatrixXd::Identity(2, 2);
  const MatrixXd b = matrix({{0.0}, {1.0}});
  const MatrixXd r = MatrixXd::Constant(1, 1, 1.0);
  const auto care = [](MatrixXd A, MatrixXd B, MatrixXd Q, MatrixXd R) {
    return rejection([=] { ContinuousAlgebraicRiccatiEquation(A, B, Q, R); });
  };
  using Rejection = std::pair<std::string, std::string>;

  CHECK(care(matrix({{0, 1, 0}, {0, 0, 1}}), b, I, r) ==
        Rejection{"A", "A = [[0, 1, 0], [0, 0, 1]]: is 2x3; expected a non-empty square matrix"});
  CHECK(care(kPaperA, matrix({{0}, {1}, {2}}), I, r) ==
        Rejection{"B",
                  "B = [[0], [1], [2]]: is 3x1; expected 2 rows (as A) and at least one "
                  "column"});
  CHECK(care(kPaperA, b, MatrixXd::Identity(3, 3), r).second ==
        "Q = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]: is 3x3; expected 2x2 (as A)");
  CHECK(care(kPaperA, b, I, I).second ==
        "R = [[1, 0], [0, 1]]: is 2x2; expected 1x1 (one row per column of B)");
  CHECK(care(kPaperA, b, I, MatrixXd::Zero(1, 1)) ==
        Rejection{"R",
                  "R = [[0]]: is not positive definite (smallest eigenvalue 0); expected a "
                  "symmetric positive definite matrix"});
  CHECK(care(kPaperA, b, I, MatrixXd::Constant(1, 1, -0.01)).second ==
        "R = [[-0.01]]: is not positive definite (smallest eigenvalue -0.01); expected a "
        "symmetric positive definite matrix");
  CHECK(care(kPaperA, I, I, matrix({{1, 2}, {0, 1}})).second ==
        "R = [[1, 2], [0, 1]]: is not symmetric; expected a symmetric positive definite matrix");
  CHECK(care(kPaperA, b, matrix({{1, 1}, {0, 1}}), r) ==
        Rejection{"Q",
                  "Q = [[1, 1], [0, 1]]: is not symmetric; expected a symmetric positive "
                  "semidefinite matrix"});
  CHECK(care(kPaperA, b, matrix({{1, 0}, {0, -2}}), r).second ==
        "Q = [[1, 0], [0, -2]]: is not positive semidefinite (smallest eigenvalue -2); expected "
        "a symmetric matrix with eigenvalues >= 0");
  CHECK(care(kPaperA, b, matrix({{NAN, 0}, {0, 1}}), r).second ==
        "Q = [[nan, 0], [0, 1]]: has a non-finite entry");
  // A = I, B = 0: both modes unstable and unreachable.
  CHECK(care(I, MatrixXd::Zero(2, 1), I, r) ==
        Rejection{"(A, B)",
                  "(A, B) = ([[1, 0], [0, 1]], [[0], [0]]): not stabilisable: the mode "
                  "of A with eigenvalue 1 (Re >= 0) is not reachable from B (PBH test)"});
  // The unstable mode x1' = x1 carries no weight, so nothing makes the feedback move it.
  CHECK(care(matrix({{1, 0}, {0, -1}}), I, matrix({{0, 0}, {0, 1}}), I) ==
        Rejection{"(Q^1/2, A)",
                  "(Q^1/2, A) = ([[0, 0], [0, 1]], [[1, 0], [0, -1]]): not "
                  "detectable: the mode of A with eigenvalue 1 (Re >= 0) is not "
                  "weighted by Q (PBH test)"});
}

TEST_CASE("stabilisability is judged in the equation's own time domain") {
  // Eigenvalue -1.5 is stable in continuous time but outside the unit circle, and unreachable.
  const MatrixXd A = matrix({{-1.5, 0.0}, {0.0, 0.5}});
  const MatrixXd B = matrix({{0.0}, {1.0}});
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  const MatrixXd R = MatrixXd::Constant(1, 1, 1.0);
  CHECK(ContinuousAlgebraicRiccatiEquation(A, B, Q, R).residual <= 1e-12);
  CHECK(rejection([&] { DiscreteAlgebraicRiccatiEquation(A, B, Q, R); }).second ==
        "(A, B) = ([[-1.5, 0], [0, 0.5]], [[0], [1]]): not stabilisable: the mode of A with "
        "eigenvalue -1.5 (|z| >= 1) is not reachable from B (PBH test)");
  CHECK(rejection([&] {
          DiscreteAlgebraicRiccatiEquation(MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1), Q, R);
        }).first == "(A, B)");
}
