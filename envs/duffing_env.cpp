#include "envs/duffing_env.h"

#include <fmt/format.h>

#include <cmath>

#include "core/seeding.h"

namespace guidedrl {

namespace {

// RK4 steps per control period: more than 1e4 resolves no plant a control period can act on.
constexpr double kMaxSubsteps = 1e4;
// RK4 steps per episode (steps x substeps): 1e9 is about a minute of integration.
constexpr double kMaxIntegrationSteps = 1e9;

enum Signal { kTime, kX, kV, kAbsAcc, kGroundAcc, kForce, kForceRl, kForcePrior, kSignalCount };

const std::vector<std::string>& duffing_signal_names() {
  static const std::vector<std::string> names = {"time",       "x",     "v",        "abs_acc",
                                                 "ground_acc", "force", "force_rl", "force_prior"};
  return names;
}

}  // namespace

DuffingEnvOptions DuffingEnvOptions::from_config(ConfigReader& block) {
  DuffingEnvOptions o;
  o.plant.mass = block.number("mass", o.plant.mass, Range::positive());
  o.plant.damping = block.number("damping", o.plant.damping);
  o.plant.stiffness = block.number("stiffness", o.plant.stiffness);
  o.plant.cubic_stiffness = block.number("cubic_stiffness", o.plant.cubic_stiffness);
  o.dt = read_control_period(block, o.dt);
  // Bounds a run's buffers can hold: 1e7 steps is 2 days of a record at 50 Hz.
  o.steps = static_cast<int>(block.integer("steps", o.steps, Range::closed(1, 1e7)));
  o.history = static_cast<int>(block.integer("history", o.history, Range::closed(1, 1000)));
  o.cost_weights = block.numbers("cost_weights", o.cost_weights, 3, Range::non_negative());
  if (block.has("force_limit")) {
    o.force_limit = block.number("force_limit", std::nullopt, Range::positive());
  } else {
    block.accept("force_limit");
  }
  o.divergence_bound = block.number("divergence_bound", o.divergence_bound, Range::positive());

  ConfigReader integrator = block.child("integrator");
  const std::string type = integrator.string("type", "rk4", {"rk4", "dopri5"});
  o.integrator = type == "rk4" ? Integrator::kRk4 : Integrator::kDormandPrince;
  if (o.integrator == Integrator::kRk4) {
    o.substeps = static_cast<int>(
        integrator.integer("substeps", o.substeps, Range::closed(1, kMaxSubsteps)));
    if (static_cast<double>(o.steps) * o.substeps > kMaxIntegrationSteps) {
      integrator.fail(
          "substeps",
          fmt::format("{} = {} control steps of {} substeps are more than {:g} RK4 "
                      "steps per episode",
                      block.key_path("steps"), o.steps, o.substeps, kMaxIntegrationSteps));
    }
  } else {
    o.dopri.rtol = integrator.number("rtol", o.dopri.rtol, Range::positive());
    o.dopri.atol = integrator.number("atol", o.dopri.atol, Range::positive());
  }
  integrator.done();
  return o;
}

DuffingEnv::DuffingEnv(const DuffingEnvOptions& options,
                       std::unique_ptr<GroundMotionSource> ground_motion,
                       std::shared_ptr<const Prior> prior)
    : options_(options),
      ground_motion_(std::move(ground_motion)),
      controller_(std::move(prior), options.force_limit),
      dopri_(options.dopri),
      history_(controller_.guided() ? 4 : 3, options.history) {
  step_.observation.resize(history_.size());
  step_.info.signals.resize(kSignalCount);
  reset_signals_.resize(kSignalCount);
}

const std::vector<std::string>& DuffingEnv::signal_names() const { return duffing_signal_names(); }

const std::vector<float>& DuffingEnv::reset(std::optional<uint64_t> seed) {
  const uint64_t episode_seed = seed ? *seed : next_seed_;
  next_seed_ = mix_seed(episode_seed);
  track_ =
      GroundAccelerationTrack(ground_motion_->draw(episode_seed), ground_motion_->interpolation());
  state_ = {0.0, 0.0};
  measured_state_.assign(2, 0.0);
  step_index_ = 0;
  dopri_.reset();

  const double ground = track_.at(0.0);
  const double prior = controller_.prior_force(state_.data());
  prior_now_ = prior;
  std::fill(reset_signals_.begin(), reset_signals_.end(), 0.0);
  reset_signals_[kGroundAcc] = ground;
  reset_signals_[kForcePrior] = prior;
  reset_signals_[kForce] = prior;
  reset_signals_[kAbsAcc] = options_.plant.absolute_acceleration(0.0, 0.0, 0.0);
  const double current[4] = {reset_signals_[kAbsAcc], ground, 0.0, prior};
  history_.reset(current);
  history_.write(step_.observation.data());
  step_.reward = 0.0;
  step_.terminated = step_.truncated = false;
  step_.info.cost = 0.0;
  step_.info.termination_reason.clear();
  return step_.observation;
}

bool DuffingEnv::integrate(double u, double t0, double t1) {
  const DuffingParameters plant = options_.plant;  // a local copy cannot alias state_
  bool reached = true;
  track_.for_each_piece(t0, t1, [&](double ta, double tb, double ag0, double slope) {
    if (!reached) return;
    const auto rhs = [&](double t, const OdeState<2>& y, OdeState<2>& dy) {
      plant.derivative(y, u, ag0 + slope * (t - ta), dy);
    };
    if (options_.integrator == DuffingEnvOptions::Integrator::kRk4) {
      const int substeps =
          std::max(1, static_cast<int>(std::lround(options_.substeps * (tb - ta) / options_.dt)));
      rk4_integrate<2>(rhs, ta, tb, substeps, state_);
    } else {
      reached = dopri_.integrate(rhs, ta, tb, state_);
    }
  });
  return reached;
}

const Step& DuffingEnv::step(const float* action) {
  const double t0 = step_index_ * options_.dt;
  const double t1 = (step_index_ + 1) * options_.dt;
  const ControlSplit control = controller_.compose(static_cast<double>(action[0]), prior_now_);
  const bool reached = integrate(control.total, t0, t1);
  ++step_index_;

  const double x = state_[0], v = state_[1];
  measured_state_[0] = x, measured_state_[1] = v;
  const double abs_acc = options_.plant.absolute_acceleration(x, v, control.total);
  const double ground = track_.at(t1);
  const double prior_next = controller_.prior_force(state_.data());
  prior_now_ = prior_next;
  const auto& w = options_.cost_weights;
  const double cost =
      w[0] * std::abs(x) + w[1] * std::abs(abs_acc) + w[2] * std::abs(control.total);

  auto& s = step_.info.signals;
  s[kTime] = t1, s[kX] = x, s[kV] = v, s[kAbsAcc] = abs_acc, s[kGroundAcc] = ground;
  s[kForce] = control.total, s[kForceRl] = control.rl, s[kForcePrior] = control.prior;
  step_.info.cost = cost;
  step_.reward = -cost;
  step_.truncated = step_index_ >= options_.steps;
  step_.terminated = false;
  if (!reached) {
    // The state is where the integrator stalled, short of t1: end the episode as diverged.
    const DormandPrinceOptions& dopri = options_.dopri;
    step_.terminated = true;
    step_.info.termination_reason = fmt::format(
        "integrator: dopri5 did not reach t = {} s (step {}) within max_steps = {} at "
        "env.integrator.rtol = {}, atol = {}",
        t1, step_index_, dopri.max_steps, dopri.rtol, dopri.atol);
  } else if (!std::isfinite(x) || !std::isfinite(v) || std::abs(x) > options_.divergence_bound) {
    step_.terminated = true;
    step_.info.termination_reason = fmt::format(
        "divergence: |x| = {:.6g} m exceeds env.divergence_bound = {} at t = {} s "
        "(step {})",
        std::abs(x), options_.divergence_bound, t1, step_index_);
  }

  const double current[4] = {abs_acc, ground, control.rl, prior_next};
  history_.push(current);
  history_.write(step_.observation.data());
  return step_;
}

PriorContext DuffingEnv::context(const DuffingEnvOptions& options) {
  PriorContext context;
  context.state_dim = 2;
  context.force_dim = 1;
  context.control_period = options.dt;
  context.force_influence = {1.0};
  return context;
}

std::string DuffingEnv::episode_label() const { return track_.record().name; }

std::optional<LinearModel> DuffingEnv::linearization() const {
  const DuffingParameters& p = options_.plant;
  LinearModel model;
  model.state_dim = 2;
  model.force_dim = 1;
  model.A = {0.0, 1.0, -p.stiffness / p.mass, -p.damping / p.mass};
  model.B = {0.0, 1.0 / p.mass};
  model.control_period = options_.dt;
  return model;
}

Json DuffingEnv::episode_info() const {
  return record_episode_info(track_.record(), options_.steps * options_.dt);
}

namespace {

std::unique_ptr<Env> create(ConfigReader& block, const PriorFactory& prior) {
  const DuffingEnvOptions options = DuffingEnvOptions::from_config(block);
  ConfigReader motion = block.child("ground_motion", false);
  auto source = make_ground_motion(motion, options.dt);
  return std::make_unique<DuffingEnv>(options, std::move(source),
                                      prior(DuffingEnv::context(options)));
}

}  // namespace

GUIDEDRL_REGISTER(EnvRegistry, "duffing", create);

}  // namespace guidedrl
