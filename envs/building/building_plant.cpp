#include "envs/building/building_plant.h"

#include <cmath>

namespace guidedrl {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Distinct interval lengths whose discretisation is kept.
constexpr size_t kMaxCachedIntervals = 16;

}  // namespace

BuildingPlant::BuildingPlant(const BuildingEnvOptions& options)
    : options_(options), n_(options.floors()), m_(options.actuator_count()), dopri_(options.dopri) {
  const StructureModel& s = options.structure;
  const int hysteretic = static_cast<int>(options.hysteresis.size());
  lagged_ = 0;
  for (const Actuator& a : options.actuators) {
    lag_state_.push_back(a.lag > 0.0 ? 2 * n_ + hysteretic + lagged_++ : -1);
  }
  size_ = 2 * n_ + hysteretic + lagged_;
  inverse_mass_ = s.mass.inverse();
  // A shear chain's lumped masses: the nonlinear right-hand side divides instead of multiplying
  // by a dense inverse.
  diagonal_mass_ = s.mass.isDiagonal();
  inverse_mass_diagonal_ = s.mass.diagonal().cwiseInverse();
  influence_ = options.influence();

  // The applied forces F_x x + F_u command: a lagged actuator's is its state, another's the
  // command.
  MatrixXd Fx = MatrixXd::Zero(m_, size_), Fu = MatrixXd::Zero(m_, m_);
  for (int j = 0; j < m_; ++j) {
    if (lag_state_[j] >= 0) {
      Fx(j, lag_state_[j]) = 1.0;
    } else {
      Fu(j, j) = 1.0;
    }
  }
  const MatrixXd force_to_acc = inverse_mass_ * influence_;  // n x m
  Ca_ = MatrixXd::Zero(n_, size_);
  Ca_.leftCols(n_) = -inverse_mass_ * s.stiffness;
  Ca_.middleCols(n_, n_) = -inverse_mass_ * s.damping;
  Ca_ += force_to_acc * Fx;
  Da_ = force_to_acc * Fu;

  A_ = MatrixXd::Zero(size_, size_);
  A_.block(0, n_, n_, n_).setIdentity();
  A_.middleRows(n_, n_) = Ca_;
  Bu_ = MatrixXd::Zero(size_, m_);
  Bu_.middleRows(n_, n_) = Da_;
  for (int j = 0; j < m_; ++j) {
    if (lag_state_[j] < 0) continue;
    const double rate = 1.0 / options.actuators[j].lag;
    A_(lag_state_[j], lag_state_[j]) = -rate;
    Bu_(lag_state_[j], j) = rate;
  }
  Bg_ = VectorXd::Zero(size_);
  Bg_.segment(n_, n_).setConstant(-1.0);
  x_ = next_ = VectorXd::Zero(size_);
  force_ = VectorXd::Zero(m_);
  r_ = VectorXd::Zero(n_);
  sampled_.reserve(kMaxCachedIntervals);
  if (options.integrator == BuildingEnvOptions::Integrator::kExact) sampled(options.dt);
}

void BuildingPlant::reset() {
  x_.setZero();
  dopri_.reset();
}

const SampledInputModel& BuildingPlant::sampled(double h) {
  // A record's sample grid and the control grid make few interval lengths when one period divides
  // the other; otherwise the partial intervals at each step's ends all differ, and past the cache
  // each is discretised for its own step.
  for (const Sampled& s : sampled_) {
    if (std::abs(s.h - h) <= 1e-12 * h) return s.model;
  }
  if (sampled_.size() >= kMaxCachedIntervals) {
    uncached_ = SampledInputDiscretisation(A_, Bu_, Bg_, h);
    return uncached_;
  }
  sampled_.push_back({h, SampledInputDiscretisation(A_, Bu_, Bg_, h)});
  return sampled_.back().model;
}

void BuildingPlant::advance_exact(const VectorXd& command, double h, double ag0, double slope) {
  const SampledInputModel& d = sampled(h);
  next_.noalias() = d.Ad * x_;
  next_.noalias() += d.Bu * command;
  next_ += d.Bg * ag0;
  if (slope != 0.0) next_ += d.Bs * slope;
  x_.swap(next_);
}

void BuildingPlant::restoring_forces(const VectorXd& x, VectorXd& r) const {
  const std::vector<Storey>& storeys = options_.structure.storeys;
  if (storeys.empty()) {
    r.noalias() = options_.structure.stiffness * x.head(n_);
    return;
  }
  r.setZero();
  const bool hysteretic = !options_.hysteresis.empty();
  for (int k = 0; k < n_; ++k) {
    const double drift = x[k] - (k > 0 ? x[k - 1] : 0.0);
    const Storey& s = storeys[k];
    double f = s.cubic_stiffness * drift * drift * drift;
    if (hysteretic) {
      const BoucWen& h = options_.hysteresis[k];
      f += s.stiffness * (h.alpha * drift + (1.0 - h.alpha) * x[2 * n_ + k]);
    } else {
      f += s.stiffness * drift;
    }
    r[k] += f;
    if (k > 0) r[k - 1] -= f;
  }
}

void BuildingPlant::actuator_forces(const VectorXd& x, const VectorXd& command,
                                    VectorXd& force) const {
  for (int j = 0; j < m_; ++j) force[j] = lag_state_[j] < 0 ? command[j] : x[lag_state_[j]];
}

void BuildingPlant::derivative(const VectorXd& x, const VectorXd& command, double ag,
                               VectorXd& dx) const {
  // Plain loops: the vectors are a few entries long, where Eigen's per-expression overhead would
  // be most of the work of an RK4 stage.
  actuator_forces(x, command, force_);
  restoring_forces(x, r_);
  const MatrixXd& C = options_.structure.damping;
  for (int i = 0; i < n_; ++i) {
    double r = r_[i];
    for (int k = 0; k < n_; ++k) r += C(i, k) * x[n_ + k];
    for (int j = 0; j < m_; ++j) r -= influence_(i, j) * force_[j];
    r_[i] = r;
  }
  for (int i = 0; i < n_; ++i) {
    dx[i] = x[n_ + i];
    double acceleration = 0.0;
    if (diagonal_mass_) {
      acceleration = -r_[i] * inverse_mass_diagonal_[i];
    } else {
      for (int k = 0; k < n_; ++k) acceleration -= inverse_mass_(i, k) * r_[k];
    }
    dx[n_ + i] = acceleration - ag;
  }
  for (size_t k = 0; k < options_.hysteresis.size(); ++k) {
    const BoucWen& h = options_.hysteresis[k];
    const double rate = x[n_ + k] - (k > 0 ? x[n_ + k - 1] : 0.0);
    const double z = x[2 * n_ + k];
    const double az = std::abs(z);
    // |z|^(n-1) z and |z|^n, without pow() for the usual n = 1 and n = 2.
    const double power = h.n == 1.0 ? az : h.n == 2.0 ? az * az : std::pow(az, h.n);
    const double signed_power = h.n == 1.0 ? z : h.n == 2.0 ? az * z : std::pow(az, h.n - 1) * z;
    dx[2 * n_ + k] = h.A * rate - h.beta * std::abs(rate) * signed_power - h.gamma * rate * power;
  }
  for (int j = 0; j < m_; ++j) {
    if (lag_state_[j] < 0) continue;
    dx[lag_state_[j]] = (command[j] - x[lag_state_[j]]) / options_.actuators[j].lag;
  }
}

bool BuildingPlant::advance(const VectorXd& command, const GroundAccelerationTrack& track,
                            double t0, double t1) {
  bool reached = true;
  track.for_each_piece(t0, t1, [&](double ta, double tb, double ag0, double slope) {
    if (!reached) return;
    switch (options_.integrator) {
      case BuildingEnvOptions::Integrator::kExact:
        advance_exact(command, tb - ta, ag0, slope);
        return;
      case BuildingEnvOptions::Integrator::kRk4: {
        const auto rhs = [&](double t, const VectorXd& y, VectorXd& dy) {
          derivative(y, command, ag0 + slope * (t - ta), dy);
        };
        const int substeps =
            std::max(1, static_cast<int>(std::lround(options_.substeps * (tb - ta) / options_.dt)));
        rk4_.integrate(rhs, ta, tb, substeps, x_);
        return;
      }
      case BuildingEnvOptions::Integrator::kDormandPrince: {
        const auto rhs = [&](double t, const VectorXd& y, VectorXd& dy) {
          derivative(y, command, ag0 + slope * (t - ta), dy);
        };
        reached = dopri_.integrate(rhs, ta, tb, x_);
        return;
      }
    }
  });
  return reached;
}

void BuildingPlant::outputs(const VectorXd& command, VectorXd& force, VectorXd& abs_acc) const {
  actuator_forces(x_, command, force);
  if (!options_.nonlinear()) {
    abs_acc.noalias() = Ca_ * x_;
    abs_acc.noalias() += Da_ * command;
    return;
  }
  restoring_forces(x_, r_);
  r_.noalias() += options_.structure.damping * x_.segment(n_, n_);
  r_.noalias() -= influence_ * force;
  abs_acc.noalias() = -inverse_mass_ * r_;
}

}  // namespace guidedrl
