#pragma once

#include <memory>
#include <optional>

#include "core/env.h"
#include "envs/duffing_oscillator.h"
#include "envs/ground_motion/ground_acceleration_track.h"
#include "envs/guided_controller.h"
#include "envs/observation_history.h"

namespace guidedrl {

struct DuffingEnvOptions {
  DuffingParameters plant;
  double dt = 0.02;  // control period [s]; the force is held over it
  int steps = 1000;  // control steps per episode (time limit)
  int history = 4;   // observation history length l
  std::vector<double> cost_weights = {1.0, 1e-2, 1e-3};  // on |x|, |abs acc|, |u|
  std::optional<double> force_limit;                     // saturation of the applied force
  double divergence_bound = 1.0;                         // |x| beyond it ends the episode
  enum class Integrator { kRk4, kDormandPrince } integrator = Integrator::kRk4;
  int substeps = 4;  // RK4 steps per control period
  DormandPrinceOptions dopri;

  // Reads every key of an `env` block except ground_motion (validated, defaults filled).
  static DuffingEnvOptions from_config(ConfigReader& block);
};

// The base-excited Duffing oscillator under a ground-motion record, with the paper's observation
// (history of absolute acceleration, ground acceleration, RL force and prior force) and cost.
class DuffingEnv : public Env {
 public:
  DuffingEnv(const DuffingEnvOptions& options, std::unique_ptr<GroundMotionSource> ground_motion,
             std::shared_ptr<const Prior> prior);

  const std::vector<float>& reset(std::optional<uint64_t> seed) override;
  const Step& step(const float* action) override;

  int observation_dim() const override { return history_.size(); }
  int action_dim() const override { return 1; }
  int max_episode_steps() const override { return options_.steps; }
  const std::vector<std::string>& signal_names() const override;
  const std::vector<double>& reset_signals() const override { return reset_signals_; }
  std::string episode_label() const override;
  Json episode_info() const override;
  // Linear part about rest (the cubic term vanishes there), in the prior's state [x, x'].
  std::optional<LinearModel> linearization() const override;
  const Prior* prior() const override { return controller_.prior(); }
  const std::vector<double>& state() const override { return measured_state_; }
  PriorContext prior_context() const override { return context(options_); }
  // [x, x'], one force, the control period.
  static PriorContext context(const DuffingEnvOptions& options);

 private:
  // False when the Dormand-Prince integrator stalled short of t1.
  bool integrate(double u, double t0, double t1);
  void observe(double abs_acc, double ground_acc, double rl, double prior_next);

  DuffingEnvOptions options_;
  std::unique_ptr<GroundMotionSource> ground_motion_;
  GuidedController controller_;
  GroundAccelerationTrack track_;
  DormandPrince<2> dopri_;
  ObservationHistory history_;

  OdeState<2> state_{};
  std::vector<double> measured_state_ = std::vector<double>(2, 0.0);  // state_ for state()
  double prior_now_ = 0.0;  // α·fψ at the current state (observed, then applied next step)
  int step_index_ = 0;
  uint64_t next_seed_ = 0;
  Step step_;
  std::vector<double> reset_signals_;
};

}  // namespace guidedrl
