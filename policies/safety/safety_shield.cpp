#include "policies/safety/safety_shield.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/env.h"
#include "core/error.h"
#include "policies/control/riccati.h"

namespace guidedrl {

SafetyOptions SafetyOptions::from_config(ConfigReader& block) {
  SafetyOptions o;
  ConfigReader limit = block.child("limit");
  const std::string response = limit.string("response", "abs_acc", {"abs_acc", "displacement"});
  o.response = response == "abs_acc" ? Response::kAbsAcceleration : Response::kDisplacement;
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
  o.state_signals = block.strings("state_signals", o.state_signals);
  if (o.state_signals.size() != 2) {
    block.fail("state_signals", "expected the two signals of the state [x, x']");
  }
  o.ground_signal = block.string("ground_signal", o.ground_signal);
  block.done();
  return o;
}

const char* SafetyOptions::response_signal() const {
  return response == Response::kAbsAcceleration ? "abs_acc" : "x";
}

SafetyShield::SafetyShield(SafetyOptions options, Plant plant)
    : options_(std::move(options)), plant_(std::move(plant)) {
  if (plant_.action_dim != 1) {
    throw InputError(
        fmt::format("safety: the shield supports single-force plants; this env has {} forces",
                    plant_.action_dim));
  }
  const auto& names = plant_.signal_names;
  response_index_ = signal_index(names, options_.response_signal(), "safety.limit.response");
  ground_index_ = signal_index(names, options_.ground_signal, "safety.ground_signal");
  for (const auto& name : options_.state_signals) {
    state_indices_.push_back(signal_index(names, name, "safety.state_signals"));
  }
  state_.resize(state_indices_.size());
  const auto& s = options_.supervisor;
  if (s && !plant_.fallback) throw InputError("safety.supervisor: no fallback controller");
  if (s && s->predict) {
    if (!plant_.prediction_model) throw InputError("safety.supervisor.model: missing");
    const LinearOscillator& m = *plant_.prediction_model;
    Eigen::Matrix2d inputs;
    inputs << m.B(), Eigen::Vector2d(0.0, -1.0);  // force, ground acceleration
    const DiscreteTimeModel zoh = ZeroOrderHoldDiscretisation(m.A(), inputs, plant_.control_period);
    Ad_ = zoh.A;
    Bu_ = zoh.B.col(0);
    Bg_ = zoh.B.col(1);
  }
}

void SafetyShield::begin_episode(int episode, double uncontrolled_peak,
                                 const std::vector<double>& signals) {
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
  read_state(signals);
}

void SafetyShield::read_state(const std::vector<double>& signals) {
  for (size_t i = 0; i < state_indices_.size(); ++i) state_[i] = signals[state_indices_[i]];
  ground_ = signals[ground_index_];
  // The env adds the same prior on the same state to the next action; recomputing it here (a
  // gain times the state) keeps the shield independent of how the env reports it.
  prior_force_ = 0.0;
  if (plant_.guiding_prior) plant_.guiding_prior->act(state_.data(), &prior_force_);
}

double SafetyShield::bound() const { return episode_.authority.value_or(plant_.action_scale); }

SafetyShield::Prediction SafetyShield::predict() const {
  // The response one step ahead is affine in the force: r(u) = offset + slope * u.
  const Eigen::Vector2d free = Ad_ * Eigen::Vector2d(state_[0], state_[1]) + Bg_ * ground_;
  if (options_.response == SafetyOptions::Response::kDisplacement) return {free[0], Bu_[0]};
  const LinearOscillator& m = *plant_.prediction_model;
  return {-(m.damping * free[1] + m.stiffness * free[0]) / m.mass,
          (1.0 - m.damping * Bu_[1] - m.stiffness * Bu_[0]) / m.mass};
}

double SafetyShield::fallback_weight(const Prediction& next, double force, double threshold) {
  // A fallback switched in on an excited structure can jump the force, and with it the
  // acceleration. Its force is scaled by the largest weight in [0, 1] predicted to keep the
  // response below the threshold (or the weight predicted closest to it). Only scaling between
  // no force and the fallback's: a force built from the wrong model could destabilise the plant.
  const double r0 = next.offset, dr = next.slope * force;
  if (std::abs(r0 + dr) <= threshold || dr == 0.0) return 1.0;
  const double lo = std::min((-threshold - r0) / dr, (threshold - r0) / dr);
  const double hi = std::max((-threshold - r0) / dr, (threshold - r0) / dr);
  if (hi >= 0.0 && lo <= 1.0) return std::min(hi, 1.0);
  return std::clamp(-r0 / dr, 0.0, 1.0);
}

void SafetyShield::take_over() {
  supervising_ = true;
  calm_steps_ = 0;
  ++episode_.interventions;
}

bool SafetyShield::shape(float* action) {
  const auto& a = options_.authority;
  if (!supervising_ && a) {
    const double limit = a->kind == SafetyOptions::Authority::Kind::kRamp
                             ? bound()
                             : a->kappa * std::abs(prior_force_) + a->epsilon;
    action[0] = static_cast<float>(std::clamp(static_cast<double>(action[0]), -limit, limit));
  }
  const auto& s = options_.supervisor;
  if (!s) return true;
  const double threshold = s->trigger * episode_.limit;
  std::optional<Prediction> next;
  if (s->predict) next = predict();
  if (!supervising_ && next && std::abs(next->at(action[0] + prior_force_)) > threshold) {
    take_over();
  }
  if (!supervising_) return true;
  double force = 0.0;
  plant_.fallback->act(state_.data(), &force);
  if (next) force *= fallback_weight(*next, force, threshold);
  action[0] = static_cast<float>(force - prior_force_);
  ++episode_.supervised_steps;
  return false;
}

void SafetyShield::observe(const std::vector<double>& signals) {
  read_state(signals);
  const double response = std::abs(signals[response_index_]);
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
