#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// The most samples a record (read, padded or generated) may hold: 800 MB of samples is surely a
// wrong dt, duration or file.
constexpr double kMaxRecordSamples = 1e8;
// The most record samples per control period. The env integrates a control step piece by piece
// between samples (and on after the record ends), so this bounds the work of every step; 1e4 is
// a 500 kHz record at the quickstart's 50 Hz control, far finer than any accelerogram.
constexpr double kMaxSamplesPerControlPeriod = 1e4;

// A ground-acceleration history sampled at a fixed period.
struct GroundMotionRecord {
  std::string name;           // e.g. the file stem or "kanai_tajimi:<seed>"
  double dt = 0.0;            // sample period [s]
  std::vector<double> accel;  // [m/s^2], sample i at time i * dt
  uint64_t seed = 0;          // generator seed (0 for files)

  double duration() const { return accel.empty() ? 0.0 : dt * (accel.size() - 1); }
  double pga() const;
  double rms() const;
};

// What an env reports about an episode's record (Env::episode_info): name, sample period,
// duration, PGA, seed, and where free vibration begins when the record ends before the episode.
Json record_episode_info(const GroundMotionRecord& record, double episode_duration);

// How the ground acceleration is read between samples inside a control step.
enum class Interpolation {
  kHold,    // zero-order hold of the sample at the start of the interval (the paper's convention)
  kLinear,  // linear between samples (the physically better default)
};

class KanaiTajimiGenerator;

// Where an env gets the ground motion of each episode. The draw depends only on the episode's
// reset seed and on how many draws came before, so two envs reset alike see the same records.
class GroundMotionSource {
 public:
  virtual ~GroundMotionSource() = default;
  virtual std::shared_ptr<const GroundMotionRecord> draw(uint64_t seed) = 0;
  virtual Interpolation interpolation() const = 0;
  // The generator behind every draw, when there is one (for analytical checks), else nullptr.
  virtual const KanaiTajimiGenerator* generator() const { return nullptr; }
};

// Builds the source described by an `env.ground_motion` block, by `type` (default "record"):
//   "record": one file (CSV or PEER .AT2) or "builtin:NAME", optionally adjusted
//             (record_adjustments.h);
//   "kanai_tajimi": a seeded generator (kanai_tajimi.h), one realisation per episode;
//   "list": `records`, a list of record and generator blocks.
// `per_episode` ("fixed" | "cycle" | "random"; default "random" for a generator, "cycle" for a
// list) picks each episode's realisation or list entry; `interpolation` ("linear" | "hold") is
// set once per block. With a `control_period`, a record or generator sampled more than
// kMaxSamplesPerControlPeriod times per control period is refused.
std::unique_ptr<GroundMotionSource> make_ground_motion(
    ConfigReader& block, std::optional<double> control_period = std::nullopt);

}  // namespace guidedrl
