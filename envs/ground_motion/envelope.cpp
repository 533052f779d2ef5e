#include "envs/ground_motion/envelope.h"

#include <fmt/format.h>

#include <cmath>

namespace guidedrl {

double Envelope::at(double t) const {
  switch (type) {
    case Type::kNone:
      return 1.0;
    case Type::kTrapezoid:
      if (t < t1) return (t / t1) * (t / t1);
      return t <= t2 ? 1.0 : std::exp(-decay * (t - t2));
    case Type::kShinozukaSato: {
      const double t_peak = std::log(b / a) / (b - a);
      const double peak = std::exp(-a * t_peak) - std::exp(-b * t_peak);
      return (std::exp(-a * t) - std::exp(-b * t)) / peak;
    }
  }
  return 1.0;
}

Envelope Envelope::from_config(ConfigReader& block) {
  Envelope e;
  const std::string type = block.string("type", "none", {"none", "trapezoid", "shinozuka_sato"});
  if (type == "trapezoid") {
    e.type = Type::kTrapezoid;
    e.t1 = block.number("t1", std::nullopt, Range::non_negative());
    e.t2 = block.number("t2", std::nullopt, Range::non_negative());
    e.decay = block.number("decay", std::nullopt, Range::non_negative());
    if (e.t2 < e.t1) {
      block.fail("t2", fmt::format("expected t2 >= t1 = {} (the strong phase ends after it starts)",
                                   e.t1));
    }
  } else if (type == "shinozuka_sato") {
    e.type = Type::kShinozukaSato;
    e.a = block.number("a", std::nullopt, Range::positive());
    e.b = block.number("b", std::nullopt, Range::positive());
    if (e.b <= e.a) block.fail("b", fmt::format("expected b > a = {}", e.a));
  }
  block.done();
  return e;
}

}  // namespace guidedrl
