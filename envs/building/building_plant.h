#pragma once

#include <Eigen/Dense>
#include <vector>

#include "core/state_space.h"
#include "envs/building/building_options.h"
#include "envs/ground_motion/ground_acceleration_track.h"
#include "envs/integrators.h"

namespace guidedrl {

// The building's motion under its actuators' commands and the ground acceleration. The state is
// x = [q; q'; z; f]: floor displacements and velocities relative to the ground, the hysteretic
// drift of each Bouc-Wen storey, and the force of each actuator that has a lag. The commands are
// held over each call of advance() (zero-order hold); the ground acceleration follows the track
// (held or linear between its samples).
class BuildingPlant {
 public:
  explicit BuildingPlant(const BuildingEnvOptions& options);

  void reset();
  // From the current state over [t0, t1]; false when Dormand-Prince stalled short of t1.
  bool advance(const Eigen::VectorXd& command, const GroundAccelerationTrack& track, double t0,
               double t1);

  const Eigen::VectorXd& state() const { return x_; }
  // The actuators' forces and the floors' absolute accelerations q'' + a_g at the current state
  // with `command` applied.
  void outputs(const Eigen::VectorXd& command, Eigen::VectorXd& force,
               Eigen::VectorXd& abs_acc) const;

 private:
  // One discretisation of the linear plant over an interval of length h.
  struct Sampled {
    double h;
    SampledInputModel model;
  };
  const SampledInputModel& sampled(double h);
  void advance_exact(const Eigen::VectorXd& command, double h, double ag0, double slope);
  void actuator_forces(const Eigen::VectorXd& x, const Eigen::VectorXd& command,
                       Eigen::VectorXd& force) const;
  void derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& command, double ag,
                  Eigen::VectorXd& dx) const;
  // The storeys' restoring forces on the floors (K q for linear storeys).
  void restoring_forces(const Eigen::VectorXd& x, Eigen::VectorXd& r) const;

  const BuildingEnvOptions& options_;
  int n_, m_, lagged_, size_;
  std::vector<int> lag_state_;  // per actuator: its force's index in x, or -1 without lag
  Eigen::MatrixXd inverse_mass_, influence_;
  bool diagonal_mass_ = false;
  Eigen::VectorXd inverse_mass_diagonal_;
  // The linear plant x' = A x + Bu command + Bg a_g and its absolute accelerations
  // C_a x + D_a command.
  Eigen::MatrixXd A_, Bu_, Ca_, Da_;
  Eigen::VectorXd Bg_;
  std::vector<Sampled> sampled_;  // by interval length (a record finer than the control step)
  SampledInputModel uncached_;    // an interval of a length beyond the cache
  Eigen::VectorXd x_, next_;
  mutable Eigen::VectorXd force_, r_;  // work buffers of derivative()
  VectorRk4 rk4_;
  DormandPrinceSolver<Eigen::VectorXd> dopri_;
};

}  // namespace guidedrl
