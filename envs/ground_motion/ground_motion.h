#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// A ground-acceleration history sampled at a fixed period.
struct GroundMotionRecord {
  std::string name;            // e.g. the file stem or "kanai_tajimi#3"
  double dt = 0.0;             // sample period [s]
  std::vector<double> accel;   // [m/s^2], sample i at time i * dt
  uint64_t seed = 0;           // generator seed (0 for files)

  double duration() const { return accel.empty() ? 0.0 : dt * (accel.size() - 1); }
  double pga() const;
  double rms() const;
};

// How the ground acceleration is read between samples inside a control step.
enum class Interpolation {
  kHold,    // zero-order hold of the sample at the start of the interval (the paper's convention)
  kLinear,  // linear between samples (the physically better default)
};

// Where an env gets the ground motion of each episode. The draw depends only on the episode's
// reset seed and on how many episodes came before, so two envs reset alike see the same records.
class GroundMotionSource {
 public:
  virtual ~GroundMotionSource() = default;
  virtual std::shared_ptr<const GroundMotionRecord> draw(uint64_t seed) = 0;
  virtual Interpolation interpolation() const = 0;
};

// Builds the source described by an `env.ground_motion` block.
std::unique_ptr<GroundMotionSource> make_ground_motion(ConfigReader& block);

}  // namespace guidedrl
