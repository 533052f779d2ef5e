#pragma once

#include <memory>
#include <vector>

#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

// A one-sided frequency grid with the two-sided density S(omega) on it [per rad/s], so that the
// variance is the integral of S over all omega (the convention of KanaiTajimiGenerator::psd).
struct PowerSpectrum {
  std::vector<double> omega;    // [rad/s], 0 to the Nyquist frequency
  std::vector<double> density;  // S(omega)
};

// Welch's estimate averaged over every segment of every record: Hann-windowed segments of
// `segment_samples` (a power of two) with half overlap, no detrending (ground motions have zero
// mean). The records must share one sample period and be at least one segment long.
PowerSpectrum welch_psd(const std::vector<std::shared_ptr<const GroundMotionRecord>>& records,
                        int segment_samples);

}  // namespace guidedrl
