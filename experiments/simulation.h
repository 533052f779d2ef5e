#pragma once

#include <string>

#include "core/config.h"

namespace guidedrl {

// What `simulate` measured: metrics.json's content and whether the controlled episode diverged.
struct SimulationOutcome {
  Json metrics;
  bool diverged = false;
  std::string reason;
};

// One episode of the plant under its prior alone, with the uncontrolled response on the same
// record, written to `out` (replaced atomically): config.json, metrics.json and, when
// `write_timeseries`, timeseries.csv and timeseries_uncontrolled.csv. Safe to call from several
// threads at once.
// `out` is replaced only if it is an earlier output of `guidedrl simulate` (StagedDirectory's
// owner check; a sweep's point directories are marked so).
SimulationOutcome simulate_config(ConfigDocument doc, const std::string& out,
                                  bool write_timeseries = true);

}  // namespace guidedrl
