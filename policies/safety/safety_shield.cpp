#include "policies/safety/safety_shield.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/env.h"
#include "core/error.h"
#include "core/state_space.h"

namespace guidedrl {

SafetyOptions SafetyOptions::from_config(ConfigReader& block) {
  SafetyOptions o;
  ConfigReader limit = block.child("limit");
  const std::string response =
      limit.string("response", "abs_acc", {"abs_acc", "drift", "displacement"});
  o.response = response == "abs_acc" ? Response::kAbsAcceleration
               : response == "drift" ? Response::kDrift
                                     : Response::kDisplacement;
  if (limit.has("value")) {
    if (limit.has("fraction_of_uncontrolled")) {
      limit.fail("value", "give either value or fraction_of_uncontrolled, not both");
    }
    o.limit_value = limit.number("value", std::nullopt, Range::positive());
  } else {
    o.limit_fraction = limit.number("fraction_of_uncontrolled", 1.0, Range::positive());
  }
  limit.done();

  if (block.has("supervisor")) {
    ConfigReader s = block.child("supervisor");
    Supervisor sup;
    sup.trigger = s.number("trigger", sup.trigger, Range::positive());
    sup.release = s.number("release", sup.release, Range::closed(0.0, sup.trigger));
    sup.hold = static_cast<int>(s.integer("hold", sup.hold, Range::at_least(1)));
    sup.learn_from_supervised = s.boolean("learn_from_supervised", sup.learn_from_supervised);
    sup.predict = s.boolean("predict", sup.predict);
    for (const char* built_by_caller : {"alpha", "fallback", "model"}) s.accept(built_by_caller);
    s.done();
    o.supervisor = sup;
  }
  if (block.has("authority")) {
    ConfigReader a = block.child("authority");
    Authority auth;
    const std::string kind = a.string("type", std::nullopt, {"ramp", "relative"});
    if (kind == "ramp") {
      auth.kind = Authority::Kind::kRamp;
      auth.start = a.number("start", auth.start, Range::non_negative());
      auth.ramp_episodes =
          static_cast<int>(a.integer("ramp_episodes", auth.ramp_episodes, Range::at_least(1)));
    } else {
      auth.kind = Authority::Kind::kRelative;
      auth.kappa = a.number("kappa", auth.kappa, Range::non_negative());
      auth.epsilon = a.number("epsilon", auth.epsilon, Range::non_negative());
    }
    a.done();
    o.authority = auth;
  }
  if (block.has("state_signals")) {
    block.fail("state_signals",
               "the shield acts on the env's own state [q; q'] (Env::state()); "
               "remove this key");
  }
  block.accept("state_signals");
  o.ground_signal = block.string("ground_signal", o.ground_signal);
  block.done();
  return o;
}

std::vector<std::string> SafetyOptions::response_signals(
    const std::vector<std::string>& names) const {
  const char* floor_signal = response == Response::kAbsAcceleration ? "abs_acc"
                             : response == Response::kDrift         ? "drift"
                                                                    : nullptr;
  std::vector<std::string> out;
  if (floor_signal) {
    for (const int index : numbered_signals(names, floor_signal)) out.push_back(names[index]);
  }
  if (out.empty()) out.push_back(response_signal());
  return out;
}

const char* SafetyOptions::peak_metric() const {
  return response == Response::kAbsAcceleration ? "peak_abs_acceleration"
         : response == Response::kDrift         ? "peak_interstorey_drift"
                                                : "peak_displacement";
}

const char* SafetyOptions::response_signal() const {
  return response == Response::kAbsAcceleration ? "abs_acc"
         : response == Response::kDrift         ? "drift"
                                                : "x";
}

SafetyShield::SafetyShield(SafetyOptions options, Plant plant)
    : options_(std::move(options)), plant_(std::move(plant)) {
  const auto& names = plant_.signal_names;
  for (const std::string& name : options_.response_signals(names)) {
    response_indices_.push_back(signal_index(names, name, "safety.limit.response"));
  }
  ground_index_ = signal_index(names, options_.ground_signal, "safety.ground_signal");
  prior_force_ = Eigen::VectorXd::Zero(plant_.action_dim);
  const auto& s = options_.supervisor;
  if (s && !plant_.fallback) throw InputError("safety.supervisor: no fallback controller");
  if (s && s->predict) {
    if (!plant_.prediction_model) throw InputError("safety.supervisor.model: missing");
    build_prediction();
  }
}

void SafetyShield::build_prediction() {
  const StructureModel& m = *plant_.prediction_model;
  const int n = m.floors(), forces = plant_.action_dim;
  const int rows = static_cast<int>(response_indices_.size());
  const bool per_floor = options_.response != SafetyOptions::Response::kDisplacement;
  if (per_floor && rows != n) {
    throw InputError(
        fmt::format("safety.supervisor.model: has {} floors; the env has {}", n, rows));
  }
  const Eigen::MatrixXd A = m.state_matrix(), B = m.force_input(plant_.influence);
  Eigen::MatrixXd inputs(2 * n, forces + 1);
  inputs << B, m.ground_input();
  const DiscreteTimeModel zoh = ZeroOrderHoldDiscretisation(A, inputs, plant_.control_period);
  Ad_ = zoh.A;
  Bu_ = zoh.B.leftCols(forces);
  Bg_ = zoh.B.rightCols(1);
  Cy_ = Eigen::MatrixXd::Zero(rows, 2 * n);
  Dy_ = Eigen::MatrixXd::Zero(rows, forces);
  switch (options_.response) {
    case SafetyOptions::Response::kAbsAcceleration:
      // q'' + a_g = M⁻¹ (B u - C q' - K q): the velocity rows of the state equation.
      Cy_ = A.bottomRows(n);
      Dy_ = B.bottomRows(n);
      break;
    case SafetyOptions::Response::kDrift:
      for (int k = 0; k < n; ++k) {
        Cy_(k, k) = 1.0;
        if (k > 0) Cy_(k, k - 1) = -1.0;
      }
      break;
    case SafetyOptions::Response::kDisplacement:
      Cy_(0, n - 1) = 1.0;
      break;
  }
}

void SafetyShield::begin_episode(int episode, double uncontrolled_peak,
                                 const std::vector<double>& signals,
                                 const std::vector<double>& state) {
  episode_ = SafetyEpisode{};
  episode_.limit =
      options_.limit_value ? *options_.limit_value : options_.limit_fraction * uncontrolled_peak;
  const auto& a = options_.authority;
  if (a && a->kind == SafetyOptions::Authority::Kind::kRamp) {
    const double progress = std::min(1.0, (episode - 1) / static_cast<double>(a->ramp_episodes));
    episode_.authority = a->start + (plant_.action_scale - a->start) * progress;
  }
  supervising_ = false;
  calm_steps_ = 0;
  read_state(signals, state);
}

void SafetyShield::read_state(const std::vector<double>& signals,
                              const std::vector<double>& state) {
  state_ = Eigen::VectorXd::Map(state.data(), static_cast<Eigen::Index>(state.size()));
  ground_ = signals[ground_index_];
  // The env adds the same prior on the same state to the next action; recomputing it here (a
  // gain times the state) keeps the shield independent of how the env reports it.
  prior_force_.setZero();
  if (plant_.guiding_prior) plant_.guiding_prior->act(state_.data(), prior_force_.data());
}

double SafetyShield::bound() const { return episode_.authority.value_or(plant_.action_scale); }

SafetyShield::Prediction SafetyShield::predict() const {
  // The response one step ahead is affine in the forces: y(u) = offset + slope u.
  const Eigen::VectorXd free = Ad_ * state_ + Bg_ * ground_;
  return {Cy_ * free, Cy_ * Bu_ + Dy_};
}

double SafetyShield::fallback_weight(const Prediction& next, const Eigen::VectorXd& force,
                                     double threshold) {
  // A fallback switched in on an excited structure can jump the force, and with it the
  // acceleration. Its forces are scaled by the largest weight in [0, 1] predicted to keep every
  // watched response below the threshold (or, when none does, the weight predicted to keep the
  // largest closest to it). Only scaling between no force and the fallback's: a force built from
  // the wrong model could destabilise the plant.
  const Eigen::VectorXd r0 = next.offset, dr = next.slope * force;
  if ((r0 + dr).cwiseAbs().maxCoeff() <= threshold || dr.isZero()) return 1.0;
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index j = 0; j < r0.size(); ++j) {
    if (dr[j] == 0.0) {
      if (std::abs(r0[j]) > threshold) lo = 1.0, hi = 0.0;  // no weight helps this one
      continue;
    }
    const double a = (-threshold - r0[j]) / dr[j], b = (threshold - r0[j]) / dr[j];
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
  if (lo <= hi && hi >= 0.0 && lo <= 1.0) return std::min(hi, 1.0);
  if (r0.size() == 1) return std::clamp(-r0[0] / dr[0], 0.0, 1.0);
  // The largest |response| is convex in the weight: ternary search on [0, 1].
  const auto peak = [&](double w) { return (r0 + w * dr).cwiseAbs().maxCoeff(); };
  double a = 0.0, b = 1.0;
  for (int i = 0; i < 100; ++i) {
    const double m1 = a + (b - a) / 3.0, m2 = b - (b - a) / 3.0;
    if (peak(m1) <= peak(m2)) {
      b = m2;
    } else {
      a = m1;
    }
  }
  return 0.5 * (a + b);
}

void SafetyShield::take_over() {
  supervising_ = true;
  calm_steps_ = 0;
  ++episode_.interventions;
}

bool SafetyShield::shape(float* action) {
  const int forces = plant_.action_dim;
  const auto& a = options_.authority;
  if (!supervising_ && a) {
    for (int j = 0; j < forces; ++j) {
      const double limit = a->kind == SafetyOptions::Authority::Kind::kRamp
                               ? bound()
                               : a->kappa * std::abs(prior_force_[j]) + a->epsilon;
      action[j] = static_cast<float>(std::clamp(static_cast<double>(action[j]), -limit, limit));
    }
  }
  const auto& s = options_.supervisor;
  if (!s) return true;
  const double threshold = s->trigger * episode_.limit;
  std::optional<Prediction> next;
  if (s->predict) next = predict();
  if (!supervising_ && next) {
    Eigen::VectorXd candidate = prior_force_;
    for (int j = 0; j < forces; ++j) candidate[j] += action[j];
    if (next->peak(candidate) > threshold) take_over();
  }
  if (!supervising_) return true;
  Eigen::VectorXd force = Eigen::VectorXd::Zero(forces);
  plant_.fallback->act(state_.data(), force.data());
  if (next) force *= fallback_weight(*next, force, threshold);
  for (int j = 0; j < forces; ++j) action[j] = static_cast<float>(force[j] - prior_force_[j]);
  ++episode_.supervised_steps;
  return false;
}

void SafetyShield::observe(const std::vector<double>& signals, const std::vector<double>& state) {
  read_state(signals, state);
  double response = 0.0;  // the worst floor's
  for (const int index : response_indices_) response = std::max(response, std::abs(signals[index]));
  const double limit = episode_.limit;
  ++episode_.steps;
  episode_.peak_response = std::max(episode_.peak_response, response);
  if (response > limit) ++episode_.steps_above_limit;
  const auto& s = options_.supervisor;
  if (!s) return;
  if (!supervising_) {
    if (response > s->trigger * limit) take_over();
    return;
  }
  calm_steps_ = response < s->release * limit ? calm_steps_ + 1 : 0;
  if (calm_steps_ >= s->hold) supervising_ = false;
}

}  // namespace guidedrl
