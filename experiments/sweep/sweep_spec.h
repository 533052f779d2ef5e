#pragma once

#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// One config change of a sweep point.
struct SweepOverride {
  std::string path;  // dotted config path, e.g. "prior.alpha"
  Json value;
};

// One dimension of the sweep's Cartesian product: a single path (a plain axis), several paths
// varied together (a zip group), or the sub-keys of one object drawn at random.
struct SweepAxis {
  std::vector<std::string> paths;
  std::vector<std::vector<Json>> points;  // per point, one value per path
  bool random = false;
};

// A resolved `sweep` block: which command each point runs, its axes, and how the report groups
// and shows the results.
struct SweepSpec {
  std::string command;                // "run" or "simulate"
  std::vector<SweepAxis> axes;        // in the product, the last axis varies fastest
  std::vector<std::string> group_by;  // report groups: every path except "seed" by default
  std::vector<std::string> metrics;   // table.md columns; '*' matches one path segment
  bool timeseries = true;             // simulate points write their time series

  size_t size() const;
  // Every path the sweep sets, in axis order (the override columns of index.csv).
  std::vector<std::string> paths() const;
  // The overrides of point `index` (0 <= index < size()).
  std::vector<SweepOverride> point(size_t index) const;

  Json to_json() const;  // what sweep.json stores
  static SweepSpec from_json(const Json& json);
};

// Reads and removes the `sweep` block of `doc` and adds one axis per `--sweep path=v1,v2,...`.
// Errors name the config file, the JSON path, the value and what is accepted.
SweepSpec read_sweep(ConfigDocument& doc, const std::vector<std::string>& cli_axes);

// The config of one point: `base` with the point's overrides applied.
Json point_config(const Json& base, const std::vector<SweepOverride>& overrides);

}  // namespace guidedrl
