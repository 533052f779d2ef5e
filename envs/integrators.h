#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace guidedrl {

template <size_t N>
using OdeState = std::array<double, N>;

// One classical Runge-Kutta step of y' = f(t, y) over [t, t + h].
template <size_t N, class Rhs>
void rk4_step(const Rhs& f, double t, double h, OdeState<N>& y) {
  OdeState<N> k1, k2, k3, k4, tmp;
  f(t, y, k1);
  for (size_t i = 0; i < N; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
  f(t + 0.5 * h, tmp, k2);
  for (size_t i = 0; i < N; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
  f(t + 0.5 * h, tmp, k3);
  for (size_t i = 0; i < N; ++i) tmp[i] = y[i] + h * k3[i];
  f(t + h, tmp, k4);
  for (size_t i = 0; i < N; ++i) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

// `substeps` equal RK4 steps over [t0, t1].
template <size_t N, class Rhs>
void rk4_integrate(const Rhs& f, double t0, double t1, int substeps, OdeState<N>& y) {
  const double h = (t1 - t0) / substeps;
  for (int s = 0; s < substeps; ++s) rk4_step<N>(f, t0 + s * h, h, y);
}

// RK4 for a state of run-time size; the stage buffers are kept between calls, so that a step
// allocates nothing.
class VectorRk4 {
 public:
  // `substeps` equal steps of y' = f(t, y) over [t0, t1]; f(t, y, dy) writes dy.
  template <class Rhs>
  void integrate(const Rhs& f, double t0, double t1, int substeps, Eigen::VectorXd& y) {
    const Eigen::Index n = y.size();
    k1_.resize(n), k2_.resize(n), k3_.resize(n), k4_.resize(n), tmp_.resize(n);
    const double h = (t1 - t0) / substeps;
    // Plain loops, as in rk4_step: on a few entries Eigen's expressions cost more than the sums.
    for (int s = 0; s < substeps; ++s) {
      const double t = t0 + s * h;
      f(t, y, k1_);
      for (Eigen::Index i = 0; i < n; ++i) tmp_[i] = y[i] + 0.5 * h * k1_[i];
      f(t + 0.5 * h, tmp_, k2_);
      for (Eigen::Index i = 0; i < n; ++i) tmp_[i] = y[i] + 0.5 * h * k2_[i];
      f(t + 0.5 * h, tmp_, k3_);
      for (Eigen::Index i = 0; i < n; ++i) tmp_[i] = y[i] + h * k3_[i];
      f(t + h, tmp_, k4_);
      for (Eigen::Index i = 0; i < n; ++i) {
        y[i] += h / 6.0 * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
      }
    }
  }

 private:
  Eigen::VectorXd k1_, k2_, k3_, k4_, tmp_;
};

struct DormandPrinceOptions {
  double rtol = 1e-8;
  double atol = 1e-10;
  int max_steps = 100000;  // per integrate() call
};

// Adaptive Dormand-Prince 5(4) with the usual error-per-step control (the method of MATLAB's
// ode45 and SciPy's RK45). Keeps its step size between calls, so consecutive control intervals
// start from the last accepted step. Returns false when max_steps was exhausted. State is a
// std::array (OdeState) or an Eigen vector of run-time size.
template <class State>
class DormandPrinceSolver {
 public:
  explicit DormandPrinceSolver(DormandPrinceOptions options = {}) : options_(options) {}

  void reset() { h_ = 0.0; }

  template <class Rhs>
  bool integrate(const Rhs& f, double t0, double t1, State& y) {
    static constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    static constexpr double a21 = 1.0 / 5;
    static constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
    static constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    static constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                            a54 = -212.0 / 729;
    static constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                            a64 = 49.0 / 176, a65 = -5103.0 / 18656;
    static constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192,
                            b5 = -2187.0 / 6784, b6 = 11.0 / 84;
    // Difference between the 5th- and the embedded 4th-order weights.
    static constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                            e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;

    const double span = t1 - t0;
    if (h_ <= 0.0) h_ = std::min(span, initial_step(f, t0, y));
    double t = t0;
    const size_t N = static_cast<size_t>(y.size());
    State k1 = y, k2 = y, k3 = y, k4 = y, k5 = y, k6 = y, k7 = y, tmp = y, y_new = y;
    f(t, y, k1);
    for (int step = 0; step < options_.max_steps; ++step) {
      if (t >= t1) return true;
      const double h = std::min(h_, t1 - t);
      for (size_t i = 0; i < N; ++i) tmp[i] = y[i] + h * a21 * k1[i];
      f(t + c2 * h, tmp, k2);
      for (size_t i = 0; i < N; ++i) tmp[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
      f(t + c3 * h, tmp, k3);
      for (size_t i = 0; i < N; ++i) tmp[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
      f(t + c4 * h, tmp, k4);
      for (size_t i = 0; i < N; ++i) {
        tmp[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
      }
      f(t + c5 * h, tmp, k5);
      for (size_t i = 0; i < N; ++i) {
        tmp[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
      }
      f(t + h, tmp, k6);
      for (size_t i = 0; i < N; ++i) {
        y_new[i] = y[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
      }
      f(t + h, y_new, k7);
      double error = 0.0;
      for (size_t i = 0; i < N; ++i) {
        const double e =
            h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
        const double scale =
            options_.atol + options_.rtol * std::max(std::abs(y[i]), std::abs(y_new[i]));
        error += (e / scale) * (e / scale);
      }
      error = std::sqrt(error / N);
      const double factor =
          error == 0.0 ? 10.0 : std::clamp(0.9 * std::pow(error, -0.2), 0.2, 10.0);
      if (error <= 1.0) {
        t = (h == t1 - t) ? t1 : t + h;
        y = y_new;
        k1 = k7;  // first-same-as-last
        // A step shortened to land on t1 says nothing about the next step's size.
        if (h == h_ || factor < 1.0) h_ = h * factor;
      } else {
        h_ = h * std::max(0.2, factor);
      }
      if (!(h_ > 0.0) || !std::isfinite(h_)) return false;
    }
    return t >= t1;
  }

 private:
  // Hairer-Norsett-Wanner's starting step estimate.
  template <class Rhs>
  double initial_step(const Rhs& f, double t0, const State& y) const {
    const size_t N = static_cast<size_t>(y.size());
    State f0 = y, f1 = y, y1 = y;
    f(t0, y, f0);
    double d0 = 0, d1 = 0;
    for (size_t i = 0; i < N; ++i) {
      const double scale = options_.atol + options_.rtol * std::abs(y[i]);
      d0 += (y[i] / scale) * (y[i] / scale);
      d1 += (f0[i] / scale) * (f0[i] / scale);
    }
    d0 = std::sqrt(d0 / N), d1 = std::sqrt(d1 / N);
    const double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    for (size_t i = 0; i < N; ++i) y1[i] = y[i] + h0 * f0[i];
    f(t0 + h0, y1, f1);
    double d2 = 0;
    for (size_t i = 0; i < N; ++i) {
      const double scale = options_.atol + options_.rtol * std::abs(y[i]);
      d2 += ((f1[i] - f0[i]) / scale) * ((f1[i] - f0[i]) / scale);
    }
    d2 = std::sqrt(d2 / N) / h0;
    const double h1 = std::max(d1, d2) <= 1e-15 ? std::max(1e-6, h0 * 1e-3)
                                                : std::pow(0.01 / std::max(d1, d2), 0.2);
    return std::min(100 * h0, h1);
  }

  DormandPrinceOptions options_;
  double h_ = 0.0;
};

template <size_t N>
using DormandPrince = DormandPrinceSolver<OdeState<N>>;

}  // namespace guidedrl
