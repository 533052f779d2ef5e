#pragma once

#include "core/config.h"

namespace guidedrl {

// A deterministic modulating function e(t) with max 1 that turns a stationary process into a
// nonstationary ground motion (quiet lead-in, strong phase, decay).
struct Envelope {
  enum class Type {
    kNone,           // e = 1
    kTrapezoid,      // Amin-Ang / Jennings: (t/t1)^2, then 1 until t2, then exp(-decay (t - t2))
    kShinozukaSato,  // (exp(-a t) - exp(-b t)) / max, b > a > 0
  };
  Type type = Type::kNone;
  double t1 = 0.0, t2 = 0.0, decay = 0.0;  // trapezoid [s, s, 1/s]
  double a = 0.0, b = 0.0;                 // Shinozuka-Sato [1/s]

  double at(double t) const;

  // Reads an `envelope` block: `type` and the keys of that type.
  static Envelope from_config(ConfigReader& block);
};

}  // namespace guidedrl
