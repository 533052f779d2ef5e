#pragma once

#include <optional>
#include <utility>

#include "core/config.h"
#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

// What a `record` block may change about a record, applied in this order: stretch its time axis,
// cut the time window, scale (by a factor or to a target PGA), pad with trailing zeros. Samples
// are never resampled.
struct RecordAdjustments {
  // Factor on the sample period: a structure whose first natural period is r times another's
  // meets the record with time_scale = r as the other meets the original (time similitude).
  double time_scale = 1.0;
  std::optional<std::pair<double, double>> window;  // [t_start, t_end] [s]; time restarts at 0
  double scale = 1.0;                               // factor on every sample
  std::optional<double> target_pga;                 // [m/s^2]; replaces `scale`
  std::optional<double> pad_to_duration;            // [s] zeros appended up to this duration

  bool empty() const {
    return time_scale == 1.0 && !window && scale == 1.0 && !target_pga && !pad_to_duration;
  }

  // Reads `time_scale`, `window`, `scale`, `target_pga` and `pad_to_duration` of a record block.
  static RecordAdjustments from_config(ConfigReader& block);

  // The adjusted copy; checks against the record (a window beyond its end, a zero PGA) fail with
  // a message naming the key of `block`.
  GroundMotionRecord apply(const GroundMotionRecord& record, const ConfigReader& block) const;
};

}  // namespace guidedrl
