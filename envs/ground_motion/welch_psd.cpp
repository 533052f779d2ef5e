#include "envs/ground_motion/welch_psd.h"

#include <cmath>
#include <complex>
#include <stdexcept>

namespace guidedrl {

namespace {

// In-place iterative radix-2 FFT (size a power of two).
void fft(std::vector<std::complex<double>>& x) {
  const size_t n = x.size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  for (size_t length = 2; length <= n; length <<= 1) {
    const std::complex<double> root = std::polar(1.0, -2.0 * M_PI / length);
    for (size_t start = 0; start < n; start += length) {
      std::complex<double> w = 1.0;
      for (size_t k = 0; k < length / 2; ++k) {
        const std::complex<double> even = x[start + k];
        const std::complex<double> odd = x[start + k + length / 2] * w;
        x[start + k] = even + odd;
        x[start + k + length / 2] = even - odd;
        w *= root;
      }
    }
  }
}

}  // namespace

PowerSpectrum welch_psd(const std::vector<std::shared_ptr<const GroundMotionRecord>>& records,
                        int segment_samples) {
  const size_t n = static_cast<size_t>(segment_samples);
  if (segment_samples < 2 || (n & (n - 1)) != 0) {
    throw std::invalid_argument("welch_psd: segment_samples must be a power of two >= 2");
  }
  if (records.empty()) throw std::invalid_argument("welch_psd: no records");
  const double dt = records.front()->dt;
  std::vector<double> window(n);
  double window_power = 0.0;
  for (size_t i = 0; i < n; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * i / n);  // periodic Hann: exact half overlap
    window_power += window[i] * window[i];
  }

  PowerSpectrum out;
  out.omega.resize(n / 2 + 1);
  out.density.assign(n / 2 + 1, 0.0);
  for (size_t k = 0; k <= n / 2; ++k) out.omega[k] = 2.0 * M_PI * k / (n * dt);
  std::vector<std::complex<double>> buffer(n);
  size_t segments = 0;
  for (const auto& record : records) {
    if (std::abs(record->dt - dt) > 1e-12 * dt || record->accel.size() < n) {
      throw std::invalid_argument("welch_psd: records differ in dt or are shorter than a segment");
    }
    for (size_t start = 0; start + n <= record->accel.size(); start += n / 2) {
      for (size_t i = 0; i < n; ++i) buffer[i] = record->accel[start + i] * window[i];
      fft(buffer);
      for (size_t k = 0; k <= n / 2; ++k) out.density[k] += std::norm(buffer[k]);
      ++segments;
    }
  }
  // Periodogram dt / (2 pi sum w^2) |X_k|^2: its sum over all 2 pi / (n dt)-spaced bins of
  // (-pi/dt, pi/dt) is the windowed mean square (Parseval).
  const double scale = dt / (2.0 * M_PI * window_power * segments);
  for (double& value : out.density) value *= scale;
  return out;
}

}  // namespace guidedrl
