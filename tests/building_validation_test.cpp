// The building env against solutions that share no code with it: closed-form modal responses,
// this file's own Dormand-Prince integration of M q'' + C q' + K q = -M 1 a_g, the Bouc-Wen law
// integrated along the drift, and the Duffing env. The reference matrices come from the
// structures' JSON files or from the storeys' numbers, never from read_structure.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <iomanip>

#include "building_test_support.h"
#include "core/structure.h"
#include "envs/ground_motion/builtin_records.h"
#include "envs/integrators.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Complex = std::complex<double>;

constexpr double kPi = 3.14159265358979323846;

// The state [q; q'] at every control-step end.
using Trajectory = std::vector<VectorXd>;

// The env's [q; q'] at every step end, from its x.k and v.k signals.
Trajectory env_trajectory(const Episode& episode, int floors) {
  Trajectory out(episode.series.rows.size(), VectorXd::Zero(2 * floors));
  for (int k = 0; k < floors; ++k) {
    const std::vector<double> x = episode.column("x." + std::to_string(k + 1));
    const std::vector<double> v = episode.column("v." + std::to_string(k + 1));
    for (size_t i = 0; i < out.size(); ++i) out[i](k) = x[i], out[i](floors + k) = v[i];
  }
  return out;
}

// max over steps and floors of |env - reference|, over the peak |reference|, for the
// displacements and (separately) the velocities.
std::pair<double, double> relative_errors(const Trajectory& env, const Trajectory& reference) {
  REQUIRE(env.size() == reference.size());
  const int n = static_cast<int>(reference[0].size() / 2);
  double ex = 0, ev = 0, px = 0, pv = 0;
  for (size_t i = 0; i < env.size(); ++i) {
    ex = std::max(ex, (env[i].head(n) - reference[i].head(n)).cwiseAbs().maxCoeff());
    ev = std::max(ev, (env[i].tail(n) - reference[i].tail(n)).cwiseAbs().maxCoeff());
    px = std::max(px, reference[i].head(n).cwiseAbs().maxCoeff());
    pv = std::max(pv, reference[i].tail(n).cwiseAbs().maxCoeff());
  }
  return {ex / px, ev / pv};
}

// The ground acceleration on [k dt, (k+1) dt] as a0 + slope (t - k dt): held or linear between
// the samples (the env's two interpolations).
std::pair<double, double> piece(const std::vector<double>& a, size_t k, double dt, bool linear) {
  const double slope = linear && k + 1 < a.size() ? (a[k + 1] - a[k]) / dt : 0.0;
  return {a[k], slope};
}

// This file's own integration of q'' = -M⁻¹ (C q' + K q) - 1 a_g over each sample interval
// (where a_g is linear, so that no step straddles a kink), at rtol 1e-10.
Trajectory dopri_reference(const Matrices& m, const std::vector<double>& a, double dt, int steps,
                           bool linear) {
  const int n = static_cast<int>(m.M.rows());
  const MatrixXd MK = m.M.ldlt().solve(m.K), MC = m.M.ldlt().solve(m.C);
  DormandPrinceOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-16;
  options.max_steps = 1000000;
  DormandPrinceSolver<VectorXd> solver(options);
  VectorXd y = VectorXd::Zero(2 * n);
  Trajectory out;
  for (int k = 0; k < steps; ++k) {
    const double ta = k * dt;
    const auto [a0, slope] = piece(a, k, dt, linear);
    const auto rhs = [&, a0 = a0, slope = slope](double t, const VectorXd& x, VectorXd& dx) {
      dx.head(n) = x.tail(n);
      dx.tail(n) = -MK * x.head(n) - MC * x.tail(n);
      dx.tail(n).array() -= a0 + slope * (t - ta);
    };
    REQUIRE(solver.integrate(rhs, ta, (k + 1) * dt, y));
    out.push_back(y);
  }
  return out;
}

// Closed form through the complex modes of the first-order system x' = A x + b a_g, which holds
// for non-classical damping as well: with A = V Λ V⁻¹ each y_i = (V⁻¹ x)_i obeys
// y' = λ y + c a_g (c = V⁻¹ b), whose exact solution over a piece a_g = a0 + s τ is
// y(τ) = e^(λτ) y(0) + c [a0 (e^(λτ) - 1) / λ + s ((e^(λτ) - 1) / λ² - τ / λ)].
// (The env discretises through the exponential of an augmented matrix; eigenvectors are another
// road to the same exact solution, so agreement checks the assembly of A, b and the forcing.)
struct ComplexModes {
  Eigen::VectorXcd lambda, c;
  Eigen::MatrixXcd V;
};

ComplexModes complex_modes(const Matrices& m) {
  const int n = static_cast<int>(m.M.rows());
  MatrixXd A = MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -m.M.ldlt().solve(m.K);
  A.bottomRightCorner(n, n) = -m.M.ldlt().solve(m.C);
  VectorXd b = VectorXd::Zero(2 * n);
  b.tail(n).setConstant(-1.0);
  Eigen::EigenSolver<MatrixXd> solver(A);
  ComplexModes modes;
  modes.lambda = solver.eigenvalues();
  modes.V = solver.eigenvectors();
  modes.c = modes.V.partialPivLu().solve(b.cast<Complex>());
  return modes;
}

Trajectory complex_modal_response(const ComplexModes& modes, const std::vector<double>& a,
                                  double dt, int steps, bool linear) {
  Eigen::VectorXcd y = Eigen::VectorXcd::Zero(modes.lambda.size());
  Trajectory out;
  for (int k = 0; k < steps; ++k) {
    const auto [a0, slope] = piece(a, k, dt, linear);
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const Complex l = modes.lambda(i), e = std::exp(l * dt);
      y(i) = e * y(i) + modes.c(i) * (a0 * (e - 1.0) / l + slope * ((e - 1.0) / (l * l) - dt / l));
    }
    out.push_back((modes.V * y).real());
  }
  return out;
}

// The step a_g = a0 from t = 0 in one closed form: y(t) = c a0 (e^(λt) - 1) / λ.
Trajectory complex_modal_step(const ComplexModes& modes, double a0, double dt, int steps) {
  Trajectory out;
  for (int k = 1; k <= steps; ++k) {
    Eigen::VectorXcd y(modes.lambda.size());
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const Complex l = modes.lambda(i);
      y(i) = modes.c(i) * a0 * (std::exp(l * (k * dt)) - 1.0) / l;
    }
    out.push_back((modes.V * y).real());
  }
  return out;
}

// Classical damping: each undamped mode φ_i (φᵀ M φ = 1) is a damped oscillator
// η'' + 2 ζ ω η' + ω² η = -Γ a_g with the participation factor Γ = φᵀ M 1, and q = Σ φ_i η_i.
struct RealModes {
  VectorXd omega, zeta, gamma;
  MatrixXd phi;
};

RealModes real_modes(const MatrixXd& M, const MatrixXd& K, const VectorXd& zeta) {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> solver(K, M);
  RealModes modes;
  modes.omega = solver.eigenvalues().cwiseSqrt();
  modes.phi = solver.eigenvectors();
  modes.zeta = zeta;
  modes.gamma = modes.phi.transpose() * M * VectorXd::Ones(M.rows());
  return modes;
}

Trajectory assemble(const RealModes& modes, const std::vector<VectorXd>& eta,
                    const std::vector<VectorXd>& eta_rate) {
  Trajectory out;
  const int n = static_cast<int>(modes.phi.rows());
  for (size_t k = 0; k < eta.size(); ++k) {
    VectorXd x(2 * n);
    x.head(n) = modes.phi * eta[k];
    x.tail(n) = modes.phi * eta_rate[k];
    out.push_back(x);
  }
  return out;
}

// The textbook step response η(t) = -Γ a0 / ω² [1 - e^(-ζωt) (cos ω_d t + ζ/√(1-ζ²) sin ω_d t)].
Trajectory real_modal_step(const RealModes& modes, double a0, double dt, int steps) {
  std::vector<VectorXd> eta, rate;
  const int n = static_cast<int>(modes.omega.size());
  for (int k = 1; k <= steps; ++k) {
    const double t = k * dt;
    VectorXd e(n), r(n);
    for (int i = 0; i < n; ++i) {
      const double w = modes.omega(i), z = modes.zeta(i), wd = w * std::sqrt(1 - z * z);
      const double static_part = -modes.gamma(i) * a0 / (w * w);
      const double decay = std::exp(-z * w * t);
      e(i) = static_part *
             (1 - decay * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
      r(i) = static_part * decay * (w * w / wd) * std::sin(wd * t);
    }
    eta.push_back(e), rate.push_back(r);
  }
  return assemble(modes, eta, rate);
}

// Each mode over each piece p = -Γ (a0 + s τ): the particular solution (p0 + p1 τ)/ω² - 2ζ p1/ω³
// plus the free vibration that matches the piece's initial state, in closed form.
Trajectory real_modal_response(const RealModes& modes, const std::vector<double>& a, double dt,
                               int steps, bool linear) {
  const int n = static_cast<int>(modes.omega.size());
  VectorXd e = VectorXd::Zero(n), r = VectorXd::Zero(n);
  std::vector<VectorXd> eta, rate;
  for (int k = 0; k < steps; ++k) {
    const auto [a0, slope] = piece(a, k, dt, linear);
    for (int i = 0; i < n; ++i) {
      const double w = modes.omega(i), z = modes.zeta(i), wd = w * std::sqrt(1 - z * z);
      const double p0 = -modes.gamma(i) * a0, p1 = -modes.gamma(i) * slope;
      const double particular0 = p0 / (w * w) - 2 * z * p1 / (w * w * w);
      const double particular_rate = p1 / (w * w);
      const double A = e(i) - particular0;
      const double B = (r(i) - particular_rate + z * w * A) / wd;
      const double decay = std::exp(-z * w * dt), c = std::cos(wd * dt), s = std::sin(wd * dt);
      e(i) = particular0 + p1 * dt / (w * w) + decay * (A * c + B * s);
      r(i) = particular_rate + decay * ((wd * B - z * w * A) * c - (z * w * B + wd * A) * s);
    }
    eta.push_back(e), rate.push_back(r);
  }
  return assemble(modes, eta, rate);
}

std::vector<double> sine(double amplitude, double hz, double dt, int samples) {
  std::vector<double> a;
  for (int i = 0; i < samples; ++i) a.push_back(amplitude * std::sin(2 * kPi * hz * i * dt));
  return a;
}

StructureModel structure_of(Json block) {
  ConfigReader reader(&block, "env.structure", building_origin());
  return read_structure(reader);
}

// A 3-storey shear chain with modal (classical) damping, and its matrices and ratios as this file
// builds them.
const Json kClassicalChain = {{"storeys",
                               {{{"mass", 1000.0}, {"stiffness", 1.2e6}},
                                {{"mass", 800.0}, {"stiffness", 1.0e6}},
                                {{"mass", 600.0}, {"stiffness", 0.8e6}}}},
                              {"damping", {{"modal", {0.02, 0.03, 0.05}}}}};

RealModes classical_chain_modes() {
  MatrixXd M = VectorXd((VectorXd(3) << 1000.0, 800.0, 600.0).finished()).asDiagonal();
  MatrixXd K(3, 3);
  K << 2.2e6, -1.0e6, 0, -1.0e6, 1.8e6, -0.8e6, 0, -0.8e6, 0.8e6;
  return real_modes(M, K, (VectorXd(3) << 0.02, 0.03, 0.05).finished());
}

}  // namespace

TEST_CASE("Chung's three-storey model has its published frequencies and mass-normalised modes") {
  const StructureModel s = structure_of({{"path", "builtin:three_storey_chung"}});
  const VectorXd hz = s.natural_frequencies() / (2 * kPi);
  REQUIRE(hz.size() == 3);
  CHECK(hz(0) == Approx(2.234214).epsilon(1e-5));
  CHECK(hz(1) == Approx(6.794652).epsilon(1e-5));
  CHECK(hz(2) == Approx(11.491125).epsilon(1e-5));
  const Matrices m = builtin_matrices("three_storey_chung");
  const MatrixXd phi = s.modes();
  CHECK((phi.transpose() * m.M * phi - MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff() < 1e-12);
  const VectorXd omega = s.natural_frequencies();
  const MatrixXd residual = m.K * phi - m.M * phi * omega.cwiseAbs2().asDiagonal();
  CHECK(residual.cwiseAbs().maxCoeff() < 1e-9 * m.K.cwiseAbs().maxCoeff());
}

TEST_CASE("the linear Chung building under a step and a sine equals its complex-mode closed form") {
  // Chung's C is not classical (Φᵀ C Φ has off-diagonal terms), so undamped modes would not
  // decouple it; the complex modes of the first-order system do, exactly.
  TempDir dir;
  const Matrices m = builtin_matrices("three_storey_chung");
  const ComplexModes modes = complex_modes(m);
  const Json structure = {{"path", "builtin:three_storey_chung"}};
  const double dt = 0.02;
  const int steps = 250;
  Json env = building_env(structure, {}, steps, dt);
  env["integrator"] = {{"type", "exact"}};

  SECTION("step") {
    env["ground_motion"] = csv_record(dir, "step", std::vector<double>(steps + 1, 1.5), dt, "hold");
    const auto [ex, ev] =
        relative_errors(env_trajectory(run_env(env), 3), complex_modal_step(modes, 1.5, dt, steps));
    CHECK(ex < 1e-10);
    CHECK(ev < 1e-10);
  }
  SECTION("sine, linear between samples") {
    const std::vector<double> a = sine(2.0, 3.0, dt, steps + 1);
    env["ground_motion"] = csv_record(dir, "sine", a, dt, "linear");
    const auto [ex, ev] = relative_errors(env_trajectory(run_env(env), 3),
                                          complex_modal_response(modes, a, dt, steps, true));
    CHECK(ex < 1e-10);
    CHECK(ev < 1e-10);
  }
}

TEST_CASE("a classically damped shear chain under a step and a sine equals modal superposition") {
  // Modal damping makes each undamped mode an independent damped oscillator: the textbook
  // closed form with its participation factor, from this file's own modes and the ratios given.
  TempDir dir;
  const RealModes modes = classical_chain_modes();
  const double dt = 0.01;
  const int steps = 300;
  Json env = building_env(kClassicalChain, {}, steps, dt);
  SECTION("step") {
    env["ground_motion"] =
        csv_record(dir, "step", std::vector<double>(steps + 1, -2.0), dt, "hold");
    const auto [ex, ev] =
        relative_errors(env_trajectory(run_env(env), 3), real_modal_step(modes, -2.0, dt, steps));
    CHECK(ex < 1e-10);
    CHECK(ev < 1e-10);
  }
  SECTION("sine, held and linear") {
    const std::vector<double> a = sine(1.0, 4.0, dt, steps + 1);
    for (const bool linear : {false, true}) {
      INFO("linear " << linear);
      env["ground_motion"] = csv_record(dir, "sine", a, dt, linear ? "linear" : "hold");
      const auto [ex, ev] = relative_errors(env_trajectory(run_env(env), 3),
                                            real_modal_response(modes, a, dt, steps, linear));
      CHECK(ex < 1e-10);
      CHECK(ev < 1e-10);
    }
  }
}

TEST_CASE("the Chung building under builtin:paper_like_test equals a tight Dormand-Prince run") {
  const Json motion = {
      {"type", "record"}, {"path", "builtin:paper_like_test"}, {"interpolation", "linear"}};
  const int steps = 1000;
  const Episode episode =
      run_env(building_env({{"path", "builtin:three_storey_chung"}}, motion, steps));
  const std::vector<double>& a = builtin_record("paper_like_test")->accel;
  const Trajectory reference =
      dopri_reference(builtin_matrices("three_storey_chung"), a, 0.02, steps, true);
  const auto [ex, ev] = relative_errors(env_trajectory(episode, 3), reference);
  CHECK(ex < 1e-7);
  CHECK(ev < 1e-7);
}

TEST_CASE("Bouc-Wen storeys with alpha = 1 move as the linear storeys") {
  Json chain = {{"storeys",
                 {{{"mass", 2.0}, {"stiffness", 300.0}, {"damping", 0.6}},
                  {{"mass", 1.5}, {"stiffness", 200.0}, {"damping", 0.4}},
                  {{"mass", 1.0}, {"stiffness", 100.0}, {"damping", 0.2}}}}};
  const Json motion = {
      {"type", "record"}, {"path", "builtin:paper_like_test"}, {"interpolation", "linear"}};
  Json linear = building_env(chain, motion, 500);
  linear["integrator"] = {{"type", "rk4"}, {"substeps", 10}};
  Json hysteretic = linear;
  hysteretic["hysteresis"] = {{"type", "bouc_wen"}, {"alpha", 1.0},  {"A", 1.0},
                              {"beta", 30.0},       {"gamma", 10.0}, {"n", 1.0}};
  const Episode a = run_env(linear), b = run_env(hysteretic);
  REQUIRE(a.series.rows.size() == 500);
  REQUIRE(b.series.rows.size() == 500);
  for (const std::string family : {"x", "v", "abs_acc", "drift"}) {
    for (int k = 1; k <= 3; ++k) {
      const std::string name = family + "." + std::to_string(k);
      INFO(name);
      const std::vector<double> u = a.column(name), w = b.column(name);
      double error = 0;
      for (size_t i = 0; i < u.size(); ++i) error = std::max(error, std::abs(u[i] - w[i]));
      CHECK(error <= 1e-12 * peak_of(u));
    }
  }
  CHECK(b.result.total_cost == Approx(a.result.total_cost).epsilon(1e-12));
}

TEST_CASE("a cyclic drift traces the Bouc-Wen loop, and the storey's work balances the ground's") {
  // One undamped Bouc-Wen storey, unforced, under a slow large sine: the drift d goes round
  // yielding loops. The storey force F = k (α d + (1 - α) z) is m times the floor's absolute
  // acceleration (no damper, no actuator force), so the env's z follows from its signals. Two
  // independent checks:
  // (1) Bouc-Wen is rate independent, dz/dd = A - β sgn(d') |z|^(n-1) z - γ |z|^n, so on every
  //     step where d is monotone this file integrates z along the drift alone (Dormand-Prince in
  //     d, from the env's z at the step's start) and must land on the env's z at its end.
  // (2) Energy: m (q'' + a_g) = -F gives ½ m v(T)² + ∫ F dd = -m ∫ a_g v dt. The storey's work
  //     ∫ F dd = α k d(T)²/2 + (1 - α) k ∫ z dd is the area the loops sweep in the force-drift
  //     plane, integrated along the drift as in (1); the ground's input is integrated in time,
  //     exactly for the record's piecewise-linear a_g against a cubic Hermite v per step (v and
  //     v' = q'' at the step ends), an O(dt⁴) quadrature. (Simpson's rule would integrate the
  //     smooth sine rather than its linear interpolant, which the env sees: an O(dt²) error.)
  //     The two roads meet only if the env's dynamics and its hysteresis law agree.
  // n = 2 keeps the law smooth enough at z = 0 for this file's Dormand-Prince in d to resolve
  // the crossing at its tolerance (n = 1.5 has an unbounded second derivative there).
  TempDir dir;
  const double m = 1.0, k = 100.0, alpha = 0.1, A = 1.0, n = 2.0;
  // Ultimate z = (A / (β + γ))^(1/n) = 0.05.
  const double beta = 0.5 * A / std::pow(0.05, n), gamma = beta;
  const double dt = 0.002;
  const int steps = static_cast<int>(std::lround(4.0 / dt));  // two cycles of a 0.5 Hz sine
  const std::vector<double> a = sine(8.0, 0.5, dt, steps + 1);
  Json env = building_env({{"storeys", {{{"mass", m}, {"stiffness", k}, {"damping", 0.0}}}}},
                          csv_record(dir, "slow_sine", a, dt, "linear"), steps, dt);
  env["hysteresis"] = {{"type", "bouc_wen"}, {"alpha", alpha}, {"A", A},
                       {"beta", beta},       {"gamma", gamma}, {"n", n}};
  env["integrator"] = {{"type", "rk4"}, {"substeps", 10}};
  const Episode episode = run_env(env);
  std::vector<double> d = episode.column("drift.1"), v = episode.column("v.1");
  std::vector<double> acc = episode.column("abs_acc.1");
  REQUIRE(d.size() == static_cast<size_t>(steps));
  std::vector<double> z;
  for (size_t i = 0; i < d.size(); ++i) {
    z.push_back((-m * acc[i] / k - alpha * d[i]) / (1 - alpha));
  }
  // Rest at t = 0.
  d.insert(d.begin(), 0.0), v.insert(v.begin(), 0.0), z.insert(z.begin(), 0.0);
  acc.insert(acc.begin(), 0.0);

  const double z_ultimate = std::pow(A / (beta + gamma), 1 / n);
  DormandPrinceOptions options;
  options.rtol = 1e-13;
  options.atol = 1e-18;
  double loop_integral = 0.0;  // ∫ z dd
  int checked = 0;
  double worst = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double span = d[i] - d[i - 1];
    // A step in which the velocity changes sign turns the drift back inside it.
    if (v[i - 1] * v[i] <= 0.0) {
      loop_integral += 0.5 * (z[i - 1] + z[i]) * span;
      continue;
    }
    const double direction = span > 0 ? 1.0 : -1.0;
    // State (z, ∫ z dd) over u in [0, 1], d = d[i-1] + u span.
    const auto rhs = [&](double, const OdeState<2>& y, OdeState<2>& dy) {
      const double az = std::abs(y[0]);
      dy[0] = span * (A - beta * direction * std::pow(az, n - 1) * y[0] - gamma * std::pow(az, n));
      dy[1] = span * y[0];
    };
    DormandPrince<2> solver(options);
    OdeState<2> y = {z[i - 1], 0.0};
    REQUIRE(solver.integrate(rhs, 0.0, 1.0, y));
    worst = std::max(worst, std::abs(y[0] - z[i]));
    loop_integral += y[1];
    ++checked;
  }
  CHECK(checked > 0.95 * steps);
  CHECK(worst < 4e-9 * z_ultimate);
  // The loops reach well past yield both ways, so they enclose area.
  CHECK(*std::max_element(d.begin(), d.end()) > 3 * z_ultimate);
  CHECK(*std::min_element(d.begin(), d.end()) < -3 * z_ultimate);
  CHECK(*std::max_element(z.begin(), z.end()) > 0.9 * z_ultimate);
  CHECK(*std::min_element(z.begin(), z.end()) < -0.9 * z_ultimate);

  // -m ∫ a_g v dt; on step i, a_g = a_i + s τ and v the cubic Hermite through v, v' = q'' at
  // both ends (q'' = abs_acc - a_g).
  double ground_input = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double s = (a[i + 1] - a[i]) / dt;
    const double r0 = acc[i] - a[i], r1 = acc[i + 1] - a[i + 1];
    const double mean = v[i] / 2 + dt * r0 / 12 + v[i + 1] / 2 - dt * r1 / 12;
    const double first_moment = 3 * v[i] / 20 + dt * r0 / 30 + 7 * v[i + 1] / 20 - dt * r1 / 20;
    ground_input += -m * dt * (a[i] * mean + s * dt * first_moment);
  }
  const double elastic = alpha * k * d[steps] * d[steps] / 2;
  const double storey_work = elastic + (1 - alpha) * k * loop_integral;
  const double kinetic = 0.5 * m * v[steps] * v[steps];
  INFO(std::setprecision(12) << "ground input " << ground_input << ", storey work " << storey_work
                             << ", kinetic " << kinetic << ", worst z " << worst);
  // Most of the input is dissipated by the loops, not stored.
  CHECK(storey_work - elastic > 0.5 * ground_input);
  CHECK(std::abs(kinetic + storey_work - ground_input) < 1e-9 * ground_input);
}

TEST_CASE(
    "the uncontrolled five-storey building under the paper's test record equals Dormand-Prince") {
  GUIDEDRL_REQUIRE_SHARED(shared);
  const std::string record = *shared + "/data/paper/ground_accel_test.csv";
  const std::vector<double> a = csv_column(record, "ground_accel_m_s2");
  REQUIRE(a.size() == 1001);
  // The reference: M and K from the storeys' numbers, C = M Φ diag(2 ζ ω) Φᵀ M from this file's
  // own modes and the 1..5 % ratios.
  const VectorXd masses = (VectorXd(5) << 25e3, 20e3, 20e3, 18e3, 15e3).finished();
  const double stiffness[5] = {5e6, 4e6, 4e6, 3e6, 3e6};
  Matrices m;
  m.M = masses.asDiagonal();
  m.K = MatrixXd::Zero(5, 5);
  for (int s = 0; s < 5; ++s) {
    m.K(s, s) += stiffness[s];
    if (s > 0) {
      m.K(s - 1, s - 1) += stiffness[s];
      m.K(s - 1, s) -= stiffness[s];
      m.K(s, s - 1) -= stiffness[s];
    }
  }
  const RealModes modes =
      real_modes(m.M, m.K, (VectorXd(5) << 0.01, 0.02, 0.03, 0.04, 0.05).finished());
  m.C = m.M * modes.phi * (2 * modes.zeta.cwiseProduct(modes.omega)).asDiagonal() *
        modes.phi.transpose() * m.M;
  const Trajectory reference = dopri_reference(m, a, 0.02, 1000, true);

  const Json motion = {{"type", "record"}, {"path", record}, {"interpolation", "linear"}};
  Json chain = {{"storeys", Json::array()},
                {"damping", {{"modal", {0.01, 0.02, 0.03, 0.04, 0.05}}}}};
  for (int s = 0; s < 5; ++s) {
    chain["storeys"].push_back({{"mass", masses(s)}, {"stiffness", stiffness[s]}});
  }
  for (const Json& structure : {Json{{"path", "builtin:five_storey_shear"}}, chain}) {
    INFO(structure.dump());
    const auto [ex, ev] = relative_errors(
        env_trajectory(run_env(building_env(structure, motion, 1000)), 5), reference);
    CHECK(ex < 1e-7);
    CHECK(ev < 1e-7);
  }
}

TEST_CASE("a one-storey cubic building is the Duffing env") {
  const Json motion = {
      {"type", "record"}, {"path", "builtin:paper_like_test"}, {"interpolation", "hold"}};
  const Json integrator = {{"type", "rk4"}, {"substeps", 4}};
  Json building = building_env(
      {{"storeys",
        {{{"mass", 1.0}, {"stiffness", 100.0}, {"damping", 0.4}, {"cubic_stiffness", 1.0}}}}},
      motion, 1000);
  building["integrator"] = integrator;
  building["cost"] = {{"displacement", 1.0}, {"abs_acc", 1e-2}, {"force", 1e-3}};
  const Json duffing = {{"type", "duffing"},
                        {"mass", 1.0},
                        {"stiffness", 100.0},
                        {"damping", 0.4},
                        {"cubic_stiffness", 1.0},
                        {"steps", 1000},
                        {"dt", 0.02},
                        {"divergence_bound", 1e6},
                        {"cost_weights", {1.0, 1e-2, 1e-3}},
                        {"ground_motion", motion},
                        {"integrator", integrator}};
  // A force that is neither zero nor constant, so that the actuator's path is compared too.
  const auto act = [step = 0](const std::vector<float>&, float* action) mutable {
    action[0] = static_cast<float>(2.0 * std::sin(0.05 * step++));
  };
  const Episode b = run_env(building, act), f = run_env(duffing, act);
  REQUIRE(b.series.rows.size() == 1000);
  REQUIRE(f.series.rows.size() == 1000);
  for (const char* name : {"x", "v", "abs_acc", "force", "ground_acc"}) {
    INFO(name);
    const std::vector<double> u = f.column(name), w = b.column(name);
    double error = 0;
    for (size_t i = 0; i < u.size(); ++i) error = std::max(error, std::abs(u[i] - w[i]));
    CHECK(peak_of(u) > 0);
    CHECK(error <= 1e-12 * peak_of(u));
  }
  CHECK(b.result.total_cost == Approx(f.result.total_cost).epsilon(1e-12));
}
