#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <optional>

#include "core/config.h"
#include "envs/ground_motion/envelope.h"
#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

// A Kanai-Tajimi ground motion, optionally high-passed by a Clough-Penzien filter:
//   xf'' + 2 zeta_g omega_g xf' + omega_g^2 xf = -w(t)
//   a_KT = -(2 zeta_g omega_g xf' + omega_g^2 xf)   (ag = a_KT without omega_f)
//   y'' + 2 zeta_f omega_f y' + omega_f^2 y = a_KT  (only with omega_f)
//   ag = y''                                        (only with omega_f)
// driven by white noise of two-sided intensity s0 (E[w(t) w(t + tau)] = 2 pi s0 delta(tau)), then
// modulated by an envelope and, with `pga`, scaled to that peak.
struct KanaiTajimiOptions {
  double omega_g = 15.6;  // [rad/s] Tajimi's firm ground
  double zeta_g = 0.6;
  std::optional<double> omega_f;  // [rad/s] Clough-Penzien high-pass, on when set
  double zeta_f = 0.6;            // defaults to zeta_g
  double s0 = 1.0;                // [m^2/s^3] two-sided intensity of w
  std::optional<double> pga;      // [m/s^2] scale each realisation to this peak (s0 then unused)
  double dt = 0.01;               // [s]
  double duration = 20.0;         // [s]; samples at 0, dt, ..., duration
  Envelope envelope;
  uint64_t seed = 0;

  // Reads the generator keys of a `kanai_tajimi` block (all but type, per_episode and
  // interpolation): omega_g, zeta_g, omega_f, zeta_f, s0 | pga, dt, duration, envelope, seed.
  static KanaiTajimiOptions from_config(ConfigReader& block);
};

// Exact sampling of the filter at dt (Van Loan): s_{k+1} = Phi s_k + eta_k, eta_k ~ N(0, Qd), from
// the stationary state distribution, so that the unmodulated samples are exactly the continuous
// process read at t = k dt. Noise: std::mt19937_64 with our own Box-Muller transform, so a seed
// gives the same samples bit for bit on any standard library.
class KanaiTajimiGenerator {
 public:
  explicit KanaiTajimiGenerator(const KanaiTajimiOptions& options);

  const KanaiTajimiOptions& options() const { return options_; }

  // One realisation; the record's name is "kanai_tajimi:<seed>".
  GroundMotionRecord generate(uint64_t seed) const;

  // Two-sided PSD [m^2/s^3 per rad/s] of the stationary (unmodulated, s0-driven) process.
  double psd(double omega) const;
  // Its variance, the integral of psd over all omega [m^2/s^4].
  double stationary_variance() const;
  // Expected mean square over the samples of one realisation (the envelope's mean square times
  // the stationary variance); nullopt when realisations are scaled to a PGA.
  std::optional<double> expected_mean_square() const;

  // The discretisation, for checks: Phi, Qd and the stationary covariance P (P = Phi P Phi' + Qd).
  const Eigen::MatrixXd& transition() const { return phi_; }
  const Eigen::MatrixXd& noise_covariance() const { return qd_; }
  const Eigen::MatrixXd& stationary_covariance() const { return p_; }

 private:
  KanaiTajimiOptions options_;
  size_t samples_;
  Eigen::MatrixXd phi_, qd_, p_;
  Eigen::MatrixXd noise_factor_, stationary_factor_;  // L with L L' = Qd, resp. P
  Eigen::VectorXd output_;                            // ag = output_ . s
};

}  // namespace guidedrl
