#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/prior.h"
#include "policies/control/lqr_prior.h"

namespace guidedrl {

// The run config's `safety` block: a response limit, and optionally a supervisor that hands
// control to a trusted fallback controller near the limit (a simplex architecture) and a bound on
// the RL part's authority. Absent, training is exactly as without the feature.
struct SafetyOptions {
  // The protected response: the peak of |abs_acc| (absolute acceleration) or |x| (displacement).
  enum class Response { kAbsAcceleration, kDisplacement };
  Response response = Response::kAbsAcceleration;
  // The limit is `limit_value` when given, else `limit_fraction` x the uncontrolled peak of the
  // episode's record.
  std::optional<double> limit_value;
  double limit_fraction = 1.0;

  struct Supervisor {
    double trigger = 0.8;  // takes over once the response exceeds trigger x limit
    double release = 0.6;  // hands back after `hold` consecutive steps below release x limit
    int hold = 25;
    bool learn_from_supervised = true;  // store the supervisor's transitions for the learner
    // Also take over before a step whose response, predicted one step ahead on `model` from the
    // measured state, the ground acceleration and the candidate force, would exceed the trigger:
    // the RL part moves the absolute acceleration within a step, faster than a measured trigger.
    bool predict = true;
  };
  std::optional<Supervisor> supervisor;

  struct Authority {
    // kRamp: |u_rl| <= start + (action_scale - start) * min(1, (episode - 1) / ramp_episodes).
    // kRelative: |u_rl| <= kappa * |u_prior| + epsilon, u_prior the guiding prior's force.
    enum class Kind { kRamp, kRelative };
    Kind kind = Kind::kRamp;
    double start = 0.0;
    int ramp_episodes = 20;
    double kappa = 1.0;
    double epsilon = 0.05;
  };
  std::optional<Authority> authority;

  // Env signals holding the prior's state [x, x'] and the ground acceleration, read after every
  // step.
  std::vector<std::string> state_signals = {"x", "v"};
  std::string ground_signal = "ground_acc";

  // Reads every key of the block except supervisor.{alpha, fallback, model} (the fallback prior
  // and the prediction model, built by the caller).
  static SafetyOptions from_config(ConfigReader& block);
  const char* response_signal() const;  // "abs_acc" or "x"
};

// What the shield saw in one episode.
struct SafetyEpisode {
  double limit = 0.0;
  double peak_response = 0.0;
  long steps = 0;
  long steps_above_limit = 0;
  long interventions = 0;           // times the supervisor took over
  long supervised_steps = 0;        // steps it was in control
  std::optional<double> authority;  // the ramp's bound this episode
};

// Runs the `safety` block beside an env during training: before each step it shapes the RL part
// (the fallback's replacement while supervising, else the agent's action within its authority);
// after each step it reads the env's signals, tracks the limit and switches the supervisor.
class SafetyShield {
 public:
  // What the shield is built with besides its options.
  struct Plant {
    const Prior* guiding_prior = nullptr;  // the env's own prior (null for none)
    std::unique_ptr<Prior> fallback;       // the supervisor's controller, at its weight
    // The model the supervisor predicts with (required when it predicts).
    std::optional<LinearOscillator> prediction_model;
    double control_period = 0.02;
    std::vector<std::string> signal_names;  // Env::signal_names()
    int action_dim = 1;
    double action_scale = 1.0;  // the agent's RL range
  };
  SafetyShield(SafetyOptions options, Plant plant);

  const SafetyOptions& options() const { return options_; }

  // Starts an episode: the limit follows from the record's uncontrolled peak response.
  void begin_episode(int episode, double uncontrolled_peak, const std::vector<double>& signals);
  // True when the supervisor controls the next step.
  bool supervising() const { return supervising_; }
  // Limits the agent's action to its authority in place and returns true ("the agent's own
  // action"), unless the supervisor is in control (or takes over because the action is predicted
  // to cross the trigger): then writes the RL part that makes the applied force the fallback's
  // (the env adds its prior's force to it) and returns false. Single-force plants.
  bool shape(float* action);
  // After a step: the env's signals (Env::signal_names() layout).
  void observe(const std::vector<double>& signals);
  const SafetyEpisode& episode() const { return episode_; }

 private:
  void read_state(const std::vector<double>& signals);
  void take_over();
  double bound() const;
  // The response after one step of total force u, predicted on the model: offset + slope * u.
  struct Prediction {
    double offset, slope;
    double at(double u) const { return offset + slope * u; }
  };
  Prediction predict() const;
  static double fallback_weight(const Prediction& next, double force, double threshold);

  SafetyOptions options_;
  Plant plant_;
  int response_index_, ground_index_;
  std::vector<int> state_indices_;
  std::vector<double> state_;
  double ground_ = 0.0;
  double prior_force_ = 0.0;  // the guiding prior's force on the current state
  // One step of the prediction model: [x, x']+ = Ad [x, x'] + Bu u + Bg a_g.
  Eigen::Matrix2d Ad_;
  Eigen::Vector2d Bu_, Bg_;
  bool supervising_ = false;
  int calm_steps_ = 0;  // consecutive steps below release x limit while supervising
  SafetyEpisode episode_;
};

}  // namespace guidedrl
