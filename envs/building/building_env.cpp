#include "envs/building/building_env.h"

#include <fmt/format.h>

#include <cmath>

#include "core/row_major.h"
#include "core/seeding.h"

namespace guidedrl {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Standard gravity, for the weight that control forces are compared with [m/s²].
constexpr double kGravity = 9.80665;

enum Scalar {
  kTime,
  kX,
  kV,
  kAbsAcc,
  kGroundAcc,
  kForce,
  kForceRl,
  kForcePrior,
  kBaseShear,
  kScalarCount
};

// Where each per-floor and per-actuator signal sits: scalars, then blocks of n and of m values.
struct Layout {
  int n, m;
  int x(int k) const { return kScalarCount + k; }
  int v(int k) const { return kScalarCount + n + k; }
  int abs_acc(int k) const { return kScalarCount + 2 * n + k; }
  int drift(int k) const { return kScalarCount + 3 * n + k; }
  int force(int j) const { return kScalarCount + 4 * n + j; }
  int force_rl(int j) const { return kScalarCount + 4 * n + m + j; }
  int force_prior(int j) const { return kScalarCount + 4 * n + 2 * m + j; }
  int stroke(int j) const { return kScalarCount + 4 * n + 3 * m + j; }
  int size() const { return kScalarCount + 4 * n + 4 * m; }
};

Layout layout_of(const BuildingEnvOptions& o) { return {o.floors(), o.actuator_count()}; }

bool is_prior_signal(const std::string& name) { return name.rfind("force_prior", 0) == 0; }

}  // namespace

std::vector<std::string> BuildingEnv::names_for(const BuildingEnvOptions& options) {
  std::vector<std::string> names = {"time",  "x",        "v",           "abs_acc",   "ground_acc",
                                    "force", "force_rl", "force_prior", "base_shear"};
  const Layout l = layout_of(options);
  for (const char* floor_signal : {"x", "v", "abs_acc", "drift"}) {
    for (int k = 1; k <= l.n; ++k) names.push_back(fmt::format("{}.{}", floor_signal, k));
  }
  for (const char* actuator_signal : {"force", "force_rl", "force_prior", "stroke"}) {
    for (int j = 1; j <= l.m; ++j) names.push_back(fmt::format("{}.{}", actuator_signal, j));
  }
  return names;
}

namespace {

std::vector<int> observed_indices(const BuildingObservation& observation,
                                  const std::vector<std::string>& names) {
  std::vector<int> indices;
  for (const std::string& name : observation.signals) {
    indices.push_back(signal_index(names, name, "env.observation.signals"));
  }
  return indices;
}

}  // namespace

BuildingEnv::BuildingEnv(const BuildingEnvOptions& options, const BuildingObservation& observation,
                         std::unique_ptr<GroundMotionSource> ground_motion,
                         std::shared_ptr<const Prior> prior)
    : options_(options),
      ground_motion_(std::move(ground_motion)),
      controller_(std::move(prior), std::nullopt),
      plant_(options_),
      names_(names_for(options_)),
      observed_(observed_indices(observation, names_)),
      history_(static_cast<int>(observed_.size()), observation.history) {
  const int n = options_.floors(), m = options_.actuator_count();
  floor_masses_ = options_.structure.mass.colwise().sum();
  influence_ = options_.influence();
  rl_ = prior_now_ = prior_applied_ = command_ = applied_ = force_ = VectorXd::Zero(m);
  abs_acc_ = VectorXd::Zero(n);
  int longest_delay = 0;
  for (const Actuator& a : options_.actuators) {
    longest_delay = std::max(longest_delay, a.delay_steps);
  }
  pending_.assign(longest_delay + 1, VectorXd::Zero(m));
  measured_state_.assign(2 * n, 0.0);
  observed_values_.assign(observed_.size(), 0.0);
  step_.observation.assign(history_.size(), 0.0f);
  step_.info.signals.assign(names_.size(), 0.0);
  reset_signals_.assign(names_.size(), 0.0);
}

double BuildingEnv::sensed(double value) {
  if (options_.sensor_noise > 0.0) {
    // Box-Muller on the library-independent uniform draws: the same noise on every platform.
    const double u1 = 1.0 - unit_draw(sensor_rng_);  // in (0, 1]: log(u1) is finite
    const double u2 = unit_draw(sensor_rng_);
    const PolarNormal normal = box_muller(u1, u2);
    value += options_.sensor_noise * normal.radius * std::cos(normal.angle);
  }
  const double q = options_.sensor_quantization;
  return q > 0.0 ? q * std::round(value / q) : value;
}

void BuildingEnv::observe(bool first) {
  const std::vector<double>& s = first ? reset_signals_ : step_.info.signals;
  const Layout l = layout_of(options_);
  for (size_t i = 0; i < observed_.size(); ++i) {
    const int index = observed_[i];
    // The prior's columns hold its force on the current state, which the next step applies.
    double value = s[index];
    if (index == kForcePrior) value = prior_now_[0];
    if (index >= l.force_prior(0) && index < l.force_prior(0) + l.m) {
      value = prior_now_[index - l.force_prior(0)];
    }
    observed_values_[i] = sensed(value);
  }
  if (first) {
    history_.reset(observed_values_.data());
  } else {
    history_.push(observed_values_.data());
  }
  history_.write(step_.observation.data());
}

const std::vector<float>& BuildingEnv::reset(std::optional<uint64_t> seed) {
  const uint64_t episode_seed = seed ? *seed : next_seed_;
  next_seed_ = mix_seed(episode_seed);
  sensor_rng_.seed(derive_seed(episode_seed, "sensors"));
  track_ =
      GroundAccelerationTrack(ground_motion_->draw(episode_seed), ground_motion_->interpolation());
  plant_.reset();
  step_index_ = 0;
  std::fill(measured_state_.begin(), measured_state_.end(), 0.0);
  for (VectorXd& p : pending_) p.setZero();
  pending_head_ = 0;
  rl_.setZero(), command_.setZero(), applied_.setZero(), force_.setZero(), abs_acc_.setZero();
  controller_.prior_forces(measured_state_.data(), prior_now_.data(), options_.actuator_count());
  prior_applied_ = prior_now_;
  std::fill(reset_signals_.begin(), reset_signals_.end(), 0.0);
  write_signals(0.0, reset_signals_);
  // The force each actuator applies at the start of the first step: the prior's force at rest,
  // unless the actuator lags or delays it (it then starts from zero).
  const Layout l = layout_of(options_);
  for (int j = 0; j < l.m; ++j) {
    const Actuator& a = options_.actuators[j];
    reset_signals_[l.force(j)] = a.lag > 0.0 || a.delay_steps > 0 ? 0.0 : prior_now_[j];
  }
  reset_signals_[kForce] = reset_signals_[l.force(0)];
  observe(true);
  step_.reward = 0.0;
  step_.terminated = step_.truncated = false;
  step_.info.cost = 0.0;
  step_.info.termination_reason.clear();
  return step_.observation;
}

void BuildingEnv::apply_command(const float* action) {
  for (int j = 0; j < options_.actuator_count(); ++j) {
    rl_[j] = static_cast<double>(action[j]);
    double u = rl_[j] + prior_now_[j];
    const std::optional<double>& limit = options_.actuators[j].force_limit;
    if (limit) u = std::clamp(u, -*limit, *limit);
    command_[j] = u;
  }
  prior_applied_ = prior_now_;
  const int slots = static_cast<int>(pending_.size());
  pending_head_ = (pending_head_ + 1) % slots;
  pending_[pending_head_] = command_;
  for (int j = 0; j < options_.actuator_count(); ++j) {
    const int slot = (pending_head_ - options_.actuators[j].delay_steps + slots) % slots;
    applied_[j] = pending_[slot][j];
  }
}

void BuildingEnv::write_signals(double t, std::vector<double>& s) const {
  const Layout l = layout_of(options_);
  const VectorXd& x = plant_.state();
  for (int k = 0; k < l.n; ++k) {
    s[l.x(k)] = x[k];
    s[l.v(k)] = x[l.n + k];
    s[l.abs_acc(k)] = abs_acc_[k];
    s[l.drift(k)] = x[k] - (k > 0 ? x[k - 1] : 0.0);
  }
  for (int j = 0; j < l.m; ++j) {
    s[l.force(j)] = force_[j];
    s[l.force_rl(j)] = rl_[j];
    s[l.force_prior(j)] = prior_applied_[j];
    s[l.stroke(j)] = influence_.col(j).dot(x.head(l.n));
  }
  s[kTime] = t;
  s[kX] = x[l.n - 1];
  s[kV] = x[2 * l.n - 1];
  s[kAbsAcc] = abs_acc_[l.n - 1];
  s[kGroundAcc] = track_.at(t);
  s[kForce] = force_[0];
  s[kForceRl] = rl_[0];
  s[kForcePrior] = prior_applied_[0];
  s[kBaseShear] = floor_masses_.dot(abs_acc_);
}

double BuildingEnv::cost() const {
  const int n = options_.floors();
  const VectorXd& x = plant_.state();
  const BuildingCost& w = options_.cost;
  const double displacement = w.of_max ? x.head(n).cwiseAbs().maxCoeff() : std::abs(x[n - 1]);
  const double acceleration = w.of_max ? abs_acc_.cwiseAbs().maxCoeff() : std::abs(abs_acc_[n - 1]);
  return w.displacement * displacement + w.abs_acc * acceleration + w.force * force_.lpNorm<1>();
}

std::optional<std::string> BuildingEnv::divergence(double t) const {
  const double roof = plant_.state()[options_.floors() - 1];
  if (plant_.state().allFinite() && std::abs(roof) <= options_.divergence_bound) {
    return std::nullopt;
  }
  return fmt::format(
      "divergence: |roof displacement| = {:.6g} m exceeds env.divergence_bound = {:g} at t = {} s "
      "(step {})",
      std::abs(roof), options_.divergence_bound, t, step_index_);
}

const Step& BuildingEnv::step(const float* action) {
  const double t0 = step_index_ * options_.dt;
  const double t1 = (step_index_ + 1) * options_.dt;
  apply_command(action);
  const bool reached = plant_.advance(applied_, track_, t0, t1);
  ++step_index_;
  plant_.outputs(applied_, force_, abs_acc_);
  const int n = options_.floors();
  for (int i = 0; i < 2 * n; ++i) measured_state_[i] = plant_.state()[i];
  controller_.prior_forces(measured_state_.data(), prior_now_.data(), options_.actuator_count());

  write_signals(t1, step_.info.signals);
  step_.info.cost = cost();
  step_.reward = -step_.info.cost;
  step_.truncated = step_index_ >= options_.steps;
  step_.terminated = false;
  if (!reached) {
    step_.terminated = true;
    step_.info.termination_reason = fmt::format(
        "integrator: dopri5 did not reach t = {} s (step {}) within max_steps = {} at "
        "env.integrator.rtol = {}, atol = {}",
        t1, step_index_, options_.dopri.max_steps, options_.dopri.rtol, options_.dopri.atol);
  } else if (const auto reason = divergence(t1)) {
    step_.terminated = true;
    step_.info.termination_reason = *reason;
  }
  observe(false);
  return step_;
}

Json BuildingEnv::episode_info() const {
  Json info = record_episode_info(track_.record(), options_.steps * options_.dt);
  const StructureModel& s = options_.structure;
  info["structure"] = {{"name", s.name},
                       {"floors", s.floors()},
                       {"weight", s.mass_in_kg ? Json(s.mass.sum() * kGravity) : Json()},
                       {"storey_heights", options_.storey_heights}};
  return info;
}

std::optional<LinearModel> BuildingEnv::linearization() const {
  StructureModel initial = options_.structure;
  if (!options_.hysteresis.empty()) {
    std::vector<double> tangent;
    for (size_t k = 0; k < initial.storeys.size(); ++k) {
      const BoucWen& h = options_.hysteresis[k];
      tangent.push_back(initial.storeys[k].stiffness * (h.alpha + (1.0 - h.alpha) * h.A));
    }
    initial.stiffness = shear_chain_matrix(tangent);
  }
  const MatrixXd A = initial.state_matrix();
  const MatrixXd B = initial.force_input(influence_);
  LinearModel model;
  model.state_dim = static_cast<int>(A.rows());
  model.force_dim = static_cast<int>(B.cols());
  model.A = to_row_major(A);
  model.B = to_row_major(B);
  model.control_period = options_.dt;
  return model;
}

namespace {

std::unique_ptr<Env> create(ConfigReader& block, const PriorFactory& prior_factory) {
  const BuildingEnvOptions options = BuildingEnvOptions::from_config(block);
  ConfigReader motion = block.child("ground_motion", false);
  auto source = make_ground_motion(motion, options.dt);
  std::shared_ptr<const Prior> prior = prior_factory(options.prior_context());
  const bool guided = prior && !prior->is_zero();
  const BuildingObservation observation =
      BuildingObservation::from_config(block, options, guided, BuildingEnv::names_for(options));
  return std::make_unique<BuildingEnv>(options, observation, std::move(source), prior);
}

}  // namespace

GUIDEDRL_REGISTER(EnvRegistry, "building", create);

}  // namespace guidedrl
