#pragma once

#include <Eigen/Dense>
#include <memory>
#include <random>
#include <vector>

#include "core/env.h"
#include "envs/building/building_options.h"
#include "envs/building/building_plant.h"
#include "envs/ground_motion/ground_acceleration_track.h"
#include "envs/guided_controller.h"
#include "envs/observation_history.h"

namespace guidedrl {

// A multi-storey building under a ground-motion record, driven by m actuators: the RL action and
// the prior's output have one force per actuator, summed and saturated per actuator, then delayed
// and lagged as the actuator specifies. Signals: time, x, v, abs_acc (the roof's), ground_acc,
// force, force_rl, force_prior (actuator 1), base_shear (1ᵀ M (q'' + 1 a_g)); per floor k = 1..n
// x.k, v.k, abs_acc.k, drift.k; per actuator j = 1..m force.j (applied), force_rl.j,
// force_prior.j (commanded parts) and stroke.j (the drift across it, influenceᵀ q).
class BuildingEnv : public Env {
 public:
  // The observation's signals are among names_for(options).
  BuildingEnv(const BuildingEnvOptions& options, const BuildingObservation& observation,
              std::unique_ptr<GroundMotionSource> ground_motion,
              std::shared_ptr<const Prior> prior);
  // The plant refers to options_: the env stays where it was built.
  BuildingEnv(const BuildingEnv&) = delete;
  BuildingEnv& operator=(const BuildingEnv&) = delete;

  // The signal names of a building with these options (fixed before the env exists, so that the
  // observation can be checked against them).
  static std::vector<std::string> names_for(const BuildingEnvOptions& options);

  const std::vector<float>& reset(std::optional<uint64_t> seed) override;
  const Step& step(const float* action) override;

  int observation_dim() const override { return history_.size(); }
  int action_dim() const override { return options_.actuator_count(); }
  int max_episode_steps() const override { return options_.steps; }
  const std::vector<std::string>& signal_names() const override { return names_; }
  const std::vector<double>& reset_signals() const override { return reset_signals_; }
  std::string episode_label() const override { return track_.record().name; }
  Json episode_info() const override;
  const Prior* prior() const override { return controller_.prior(); }
  const std::vector<double>& state() const override { return measured_state_; }
  PriorContext prior_context() const override { return options_.prior_context(); }
  // About rest, on [q; q'] and the actuators' forces (their lag left out); a Bouc-Wen storey
  // counts with its initial stiffness k (α + (1 - α) A).
  std::optional<LinearModel> linearization() const override;

 private:
  void apply_command(const float* action);
  void write_signals(double t, std::vector<double>& s) const;
  double cost() const;
  std::optional<std::string> divergence(double t) const;
  void observe(bool first);
  double sensed(double value);

  BuildingEnvOptions options_;
  std::unique_ptr<GroundMotionSource> ground_motion_;
  GuidedController controller_;
  BuildingPlant plant_;
  GroundAccelerationTrack track_;
  std::vector<std::string> names_;
  std::vector<int> observed_;  // signal index of each observed signal
  ObservationHistory history_;

  Eigen::RowVectorXd floor_masses_;  // 1ᵀ M
  Eigen::MatrixXd influence_;
  // Per actuator: the RL part, the prior's force on the current state, the command (their
  // saturated sum) and the command applied this step (after its delay).
  Eigen::VectorXd rl_, prior_now_, prior_applied_, command_, applied_;
  std::vector<Eigen::VectorXd> pending_;  // the last commands, newest at pending_head_
  int pending_head_ = 0;
  Eigen::VectorXd force_, abs_acc_;
  std::vector<double> measured_state_, observed_values_;
  std::mt19937_64 sensor_rng_;  // seeded from the episode's seed
  int step_index_ = 0;
  uint64_t next_seed_ = 0;
  Step step_;
  std::vector<double> reset_signals_;
};

}  // namespace guidedrl
