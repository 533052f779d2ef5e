#pragma once

#include <cmath>
#include <memory>

#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

// The continuous ground acceleration ag(t) of a sampled record: held or linearly interpolated
// between samples, zero after the record ends (free vibration). An integrator asks for the pieces
// of an interval on which ag is linear, so that its substeps follow the record's samples.
class GroundAccelerationTrack {
 public:
  GroundAccelerationTrack() = default;
  GroundAccelerationTrack(std::shared_ptr<const GroundMotionRecord> record,
                          Interpolation interpolation)
      : record_(std::move(record)), interpolation_(interpolation) {}

  const GroundMotionRecord& record() const { return *record_; }

  // ag at a sample-aligned or arbitrary time t >= 0.
  double at(double t) const {
    const long i = sample_index(t);
    const Piece p = piece(i, t);
    return p.value;
  }

  // Calls visit(t_start, t_end, ag_start, slope) for each sub-interval of [t0, t1] on which ag is
  // linear (ag(t) = ag_start + slope * (t - t_start)).
  template <class F>
  void for_each_piece(double t0, double t1, F&& visit) const {
    const double dt = record_->dt;
    long i = sample_index(t0);
    double ta = t0;
    while (ta < t1) {
      double tb = (i + 1) * dt;
      if (tb >= t1 - 1e-9 * dt) tb = t1;
      const Piece p = piece(i, ta);
      visit(ta, tb, p.value, p.slope);
      ta = tb;
      ++i;
    }
  }

 private:
  struct Piece {
    double value;
    double slope;
  };

  long sample_index(double t) const {
    return static_cast<long>(std::floor(t / record_->dt + 1e-9));
  }

  Piece piece(long i, double t) const {
    const auto& a = record_->accel;
    const long n = static_cast<long>(a.size());
    if (interpolation_ == Interpolation::kHold) return {i < n ? a[i] : 0.0, 0.0};
    if (i + 1 >= n) return {i == n - 1 && t <= i * record_->dt + 1e-12 ? a[i] : 0.0, 0.0};
    const double slope = (a[i + 1] - a[i]) / record_->dt;
    return {a[i] + slope * (t - i * record_->dt), slope};
  }

  std::shared_ptr<const GroundMotionRecord> record_;
  Interpolation interpolation_ = Interpolation::kLinear;
};

}  // namespace guidedrl
