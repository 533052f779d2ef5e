#include "envs/integrators.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace guidedrl;

namespace {

// y'' + 2 ζ ω y' + ω² y = 0, y(0) = 1, y'(0) = 0: a damped oscillator with a closed-form solution.
constexpr double kOmega = 10.0, kZeta = 0.05;

void oscillator(double, const OdeState<2>& y, OdeState<2>& dy) {
  dy[0] = y[1];
  dy[1] = -2 * kZeta * kOmega * y[1] - kOmega * kOmega * y[0];
}

double exact(double t) {
  const double wd = kOmega * std::sqrt(1 - kZeta * kZeta);
  return std::exp(-kZeta * kOmega * t) *
         (std::cos(wd * t) + kZeta * kOmega / wd * std::sin(wd * t));
}

double rk4_error(int steps) {
  OdeState<2> y = {1.0, 0.0};
  rk4_integrate<2>(oscillator, 0.0, 2.0, steps, y);
  return std::abs(y[0] - exact(2.0));
}

}  // namespace

TEST_CASE("RK4 converges at fourth order on a damped linear oscillator") {
  const double e1 = rk4_error(100), e2 = rk4_error(200), e3 = rk4_error(400);
  const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
  CHECK(order1 == Approx(4.0).margin(0.15));
  CHECK(order2 == Approx(4.0).margin(0.15));
  CHECK(e3 < 1e-6);
}

TEST_CASE("Dormand-Prince meets its tolerance and carries its step across calls") {
  DormandPrince<2> solver(DormandPrinceOptions{1e-10, 1e-12, 100000});
  OdeState<2> y = {1.0, 0.0};
  // Many short calls, as the env makes one per control step.
  for (int k = 0; k < 100; ++k) REQUIRE(solver.integrate(oscillator, k * 0.02, (k + 1) * 0.02, y));
  CHECK(y[0] == Approx(exact(2.0)).margin(1e-8));

  DormandPrince<2> loose(DormandPrinceOptions{1e-4, 1e-6, 100000});
  OdeState<2> z = {1.0, 0.0};
  REQUIRE(loose.integrate(oscillator, 0.0, 2.0, z));
  const double loose_error = std::abs(z[0] - exact(2.0));
  CHECK(loose_error > std::abs(y[0] - exact(2.0)));
  CHECK(loose_error < 1e-3);
}
