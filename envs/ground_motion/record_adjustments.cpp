#include "envs/ground_motion/record_adjustments.h"

#include <fmt/format.h>

#include <cmath>

namespace guidedrl {

RecordAdjustments RecordAdjustments::from_config(ConfigReader& block) {
  RecordAdjustments r;
  if (block.has("time_scale")) {
    r.time_scale = block.number("time_scale", std::nullopt, Range::closed(1e-3, 1e3));
  }
  block.accept("time_scale");
  block.accept("window");
  block.accept("target_pga");
  block.accept("pad_to_duration");
  if (block.has("window")) {
    const auto window = block.numbers("window", std::nullopt, 2, Range::non_negative());
    if (window[1] <= window[0]) {
      block.fail("window", "expected [t_start, t_end] in seconds with t_end > t_start");
    }
    r.window = std::make_pair(window[0], window[1]);
  }
  if (block.has("target_pga")) {
    if (block.has("scale")) block.fail("scale", "set either scale or target_pga, not both");
    r.target_pga = block.number("target_pga", std::nullopt, Range::positive());
    block.accept("scale");
  } else {
    r.scale = block.number("scale", r.scale);
  }
  if (block.has("pad_to_duration")) {
    r.pad_to_duration = block.number("pad_to_duration", std::nullopt, Range::positive());
  }
  return r;
}

GroundMotionRecord RecordAdjustments::apply(const GroundMotionRecord& record,
                                            const ConfigReader& block) const {
  GroundMotionRecord out = record;
  out.dt *= time_scale;
  if (window) {
    // Sample indices stay doubles until checked: a window far beyond the record overflows long.
    const double last_sample = static_cast<double>(record.accel.size()) - 1;
    const double first = std::ceil(window->first / out.dt - 1e-9);
    const double last = std::min(last_sample, std::floor(window->second / out.dt + 1e-9));
    if (last - first < 1) {
      block.fail("window",
                 fmt::format("holds fewer than 2 samples of the record \"{}\" ({} s long, "
                             "dt = {} s)",
                             record.name, out.duration(), out.dt));
    }
    out.accel.assign(record.accel.begin() + static_cast<long>(first),
                     record.accel.begin() + static_cast<long>(last) + 1);
  }
  double factor = scale;
  if (target_pga) {
    const double pga = out.pga();
    if (pga == 0.0) {
      block.fail("target_pga", fmt::format("the record \"{}\" is all zeros", record.name));
    }
    factor = *target_pga / pga;
  }
  if (factor != 1.0) {
    for (double& value : out.accel) value *= factor;
  }
  if (pad_to_duration && out.duration() < *pad_to_duration) {
    const double samples = std::ceil(*pad_to_duration / out.dt - 1e-9) + 1;
    if (samples > kMaxRecordSamples) {
      block.fail("pad_to_duration",
                 fmt::format("{} s at the record's dt = {} s would be more than {:g} samples",
                             *pad_to_duration, out.dt, kMaxRecordSamples));
    }
    out.accel.resize(static_cast<size_t>(samples), 0.0);
  }
  return out;
}

}  // namespace guidedrl
