#include "envs/ground_motion/builtin_records.h"

#include <map>
#include <mutex>

#include "envs/ground_motion/kanai_tajimi.h"

namespace guidedrl {

namespace {

// How the parameters were chosen, from the paper's records (1001 samples at 0.02 s), which the
// product does not read:
// - Filter: their Welch PSD is nearly flat up to the Nyquist frequency (157 rad/s), rising a
//   little above 50 rad/s, with a lag-1 correlation of -0.09: nothing like Tajimi's firm ground
//   (15.6 rad/s). Fitting the KT PSD, aliased at 0.02 s, to their averaged strong-phase Welch PSD
//   (least squares on the log shape) gave omega_g = 125 rad/s, zeta_g = 0.5.
// - Envelope: a trapezoid fitted to the RMS of 0.5 s windows: train t1 = 7.5 s, t2 = 9.25 s,
//   decay 1.25 /s (strong phase 4-10 s); test t1 = 5 s, t2 = 7.25 s, decay 0.75 /s (2-9 s).
// - Intensity: scaled to the records' PGA, 5.7 and 5.4 m/s^2.
// - Seed: of 400 realisations of each, the one closest to the paper's record in its RMS and in
//   the uncontrolled response of the paper's plant (hold, RK4): peak and RMS displacement and
//   absolute acceleration (RMS of the five log ratios: 2.9 % for train, 5.7 % for test).
KanaiTajimiOptions paper_like(double t1, double t2, double decay, double pga, uint64_t seed) {
  KanaiTajimiOptions o;
  o.omega_g = 125.0;
  o.zeta_g = 0.5;
  o.pga = pga;
  o.dt = 0.02;
  o.duration = 20.0;
  o.envelope.type = Envelope::Type::kTrapezoid;
  o.envelope.t1 = t1;
  o.envelope.t2 = t2;
  o.envelope.decay = decay;
  o.seed = seed;
  return o;
}

const std::map<std::string, KanaiTajimiOptions>& builtins() {
  static const std::map<std::string, KanaiTajimiOptions> table = {
      {"paper_like_train", paper_like(7.5, 9.25, 1.25, 5.7, 5903722017661866)},
      {"paper_like_test", paper_like(5.0, 7.25, 0.75, 5.4, 6906126605886760)},
  };
  return table;
}

}  // namespace

const std::vector<std::string>& builtin_record_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : builtins()) out.push_back(entry.first);
    return out;
  }();
  return names;
}

std::shared_ptr<const GroundMotionRecord> builtin_record(const std::string& name) {
  const auto it = builtins().find(name);
  if (it == builtins().end()) return nullptr;
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const GroundMotionRecord>> generated;
  std::lock_guard<std::mutex> lock(mutex);
  auto& record = generated[name];
  if (!record) {
    GroundMotionRecord r = KanaiTajimiGenerator(it->second).generate(it->second.seed);
    r.name = name;
    record = std::make_shared<const GroundMotionRecord>(std::move(r));
  }
  return record;
}

}  // namespace guidedrl
