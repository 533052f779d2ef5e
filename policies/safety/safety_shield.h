#pragma once

#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/prior.h"
#include "core/structure.h"

namespace guidedrl {

// The run config's `safety` block: a response limit, and optionally a supervisor that hands
// control to a trusted fallback controller near the limit (a simplex architecture) and a bound on
// the RL part's authority. Absent, training is exactly as without the feature.
struct SafetyOptions {
  // The protected response: the peak absolute acceleration (of the worst floor), the peak storey
  // drift (of the worst storey) or the peak roof displacement.
  enum class Response { kAbsAcceleration, kDrift, kDisplacement };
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
    // measured state, the ground acceleration and the candidate forces, would exceed the trigger:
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

  // The env signal holding the ground acceleration, read after every step.
  std::string ground_signal = "ground_acc";

  // Reads every key of the block except supervisor.{alpha, fallback, model} (the fallback prior
  // and the prediction model, built by the caller).
  static SafetyOptions from_config(ConfigReader& block);
  // The response's signals among `names`: every floor's ("abs_acc.k", "drift.k") where the env
  // has floors, else the one-storey signal ("abs_acc"; "x" for the displacement).
  std::vector<std::string> response_signals(const std::vector<std::string>& names) const;
  // The key of the response's peak in the response metrics (metrics.json).
  const char* peak_metric() const;
  // The response's name in reports: "abs_acc", "drift" or "x".
  const char* response_signal() const;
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
    // The model the supervisor predicts with (required when it predicts), and where the plant's
    // forces act on it (n floors x m forces).
    std::optional<StructureModel> prediction_model;
    Eigen::MatrixXd influence = Eigen::MatrixXd::Ones(1, 1);
    double control_period = 0.02;
    std::vector<std::string> signal_names;  // Env::signal_names()
    int action_dim = 1;
    double action_scale = 1.0;  // the agent's RL range
  };
  SafetyShield(SafetyOptions options, Plant plant);

  const SafetyOptions& options() const { return options_; }

  // Starts an episode: the limit follows from the record's uncontrolled peak response. `signals`
  // and `state` are the env's at reset (Env::reset_signals(), Env::state()).
  void begin_episode(int episode, double uncontrolled_peak, const std::vector<double>& signals,
                     const std::vector<double>& state);
  // True when the supervisor controls the next step.
  bool supervising() const { return supervising_; }
  // Limits the agent's action (one force per actuator) to its authority in place and returns true
  // ("the agent's own action"), unless the supervisor is in control (or takes over because the
  // action is predicted to cross the trigger): then writes the RL part that makes the applied
  // forces the fallback's (the env adds its prior's forces to it) and returns false.
  bool shape(float* action);
  // After a step: the env's signals (Env::signal_names() layout) and state (Env::state()).
  void observe(const std::vector<double>& signals, const std::vector<double>& state);
  const SafetyEpisode& episode() const { return episode_; }

 private:
  void read_state(const std::vector<double>& signals, const std::vector<double>& state);
  void take_over();
  double bound() const;
  // The response components after one step of total forces u, predicted on the model:
  // offset + slope u (one row per floor or storey watched).
  struct Prediction {
    Eigen::VectorXd offset;
    Eigen::MatrixXd slope;
    double peak(const Eigen::VectorXd& u) const {
      return (offset + slope * u).cwiseAbs().maxCoeff();
    }
  };
  Prediction predict() const;
  static double fallback_weight(const Prediction& next, const Eigen::VectorXd& force,
                                double threshold);
  void build_prediction();

  SafetyOptions options_;
  Plant plant_;
  std::vector<int> response_indices_;
  int ground_index_;
  Eigen::VectorXd state_;
  double ground_ = 0.0;
  Eigen::VectorXd prior_force_;  // the guiding prior's forces on the current state
  // One step of the prediction model, x+ = Ad x + Bu u + Bg a_g on x = [q; q'], and the watched
  // response y = Cy x+ + Dy u.
  Eigen::MatrixXd Ad_, Bu_, Cy_, Dy_;
  Eigen::VectorXd Bg_;
  bool supervising_ = false;
  int calm_steps_ = 0;  // consecutive steps below release x limit while supervising
  SafetyEpisode episode_;
};

}  // namespace guidedrl
