#include "experiments/sweep/sweep_spec.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "core/seeding.h"

namespace guidedrl {

namespace {

constexpr const char* kAccepted =
    "expected a list of values, {\"range\": [start, stop, step]}, {\"linspace\": [a, b, n]} or "
    "{\"random\": {...}, \"count\": n, \"seed\": s}";

// A value that prints as an integer stays one, so that "seed" axes produce integer seeds.
Json number_value(double v) {
  if (std::abs(v - std::round(v)) < 1e-9 && std::abs(v) < 9e15) {
    return static_cast<long long>(std::llround(v));
  }
  return v;
}

std::vector<double> numbers_of(const ConfigReader& where, const std::string& key, const Json& list,
                               size_t count) {
  if (!list.is_array() || list.size() != count) {
    where.fail(key, fmt::format("expected a list of {} numbers", count));
  }
  std::vector<double> out;
  for (const Json& v : list) {
    if (!v.is_number()) where.fail(key, fmt::format("expected a list of {} numbers", count));
    out.push_back(v.get<double>());
  }
  return out;
}

std::vector<Json> range_values(const ConfigReader& where, const std::string& key,
                               const Json& spec) {
  const auto r = numbers_of(where, key, spec["range"], 3);
  if (r[2] == 0.0 || (r[1] - r[0]) / r[2] < 0.0) {
    where.fail(key,
               "range [start, stop, step]: step must be non-zero and point from start to stop");
  }
  std::vector<Json> values;
  // stop is exclusive, as in Python's range; the tolerance keeps float steps from adding a point.
  const double n = std::ceil((r[1] - r[0]) / r[2] - 1e-9);
  for (long i = 0; i < static_cast<long>(n); ++i) values.push_back(number_value(r[0] + i * r[2]));
  return values;
}

std::vector<Json> linspace_values(const ConfigReader& where, const std::string& key,
                                  const Json& spec) {
  const auto l = numbers_of(where, key, spec["linspace"], 3);
  if (l[2] < 1 || l[2] != std::floor(l[2])) {
    where.fail(key, "linspace [a, b, n]: n must be an integer >= 1");
  }
  const long n = static_cast<long>(l[2]);
  std::vector<Json> values;
  for (long i = 0; i < n; ++i) {
    values.push_back(n == 1 ? number_value(l[0])
                            : number_value(l[0] + (l[1] - l[0]) * i / (n - 1)));
  }
  return values;
}

double draw(std::mt19937_64& rng, const std::string& distribution, double p1, double p2) {
  if (distribution == "uniform") return p1 + (p2 - p1) * unit_draw(rng);
  if (distribution == "loguniform")
    return std::exp(std::log(p1) + std::log(p2 / p1) * unit_draw(rng));
  const double u1 = 1.0 - unit_draw(rng), u2 = unit_draw(rng);
  const PolarNormal z = box_muller(u1, u2);
  return p1 + p2 * z.radius * std::cos(z.angle);
}

SweepAxis random_axis(ConfigReader axes, const std::string& path) {
  ConfigReader block = axes.child(path);
  Json draws = block.raw("random");
  if (!draws.is_object() || draws.empty()) {
    block.fail("random",
               "expected {\"<subkey>\": [\"uniform\"|\"loguniform\"|\"normal\", p1, p2]}");
  }
  const long long count = block.integer("count", std::nullopt, Range::at_least(1));
  const long long seed = block.integer("seed", 0, Range::exact_non_negative());
  block.done();
  ConfigReader random = block.child("random");
  SweepAxis axis;
  axis.random = true;
  struct Draw {
    std::string distribution;
    double p1, p2;
  };
  std::vector<Draw> specs;
  for (const auto& [key, spec] : draws.items()) {
    random.accept(key);
    const std::string message =
        "expected [\"uniform\"|\"loguniform\"|\"normal\", p1, p2] (uniform: p1 < p2; loguniform: "
        "0 < p1 < p2; normal: mean, std >= 0)";
    if (!spec.is_array() || spec.size() != 3 || !spec[0].is_string() || !spec[1].is_number() ||
        !spec[2].is_number()) {
      random.fail(key, message);
    }
    Draw d{spec[0].get<std::string>(), spec[1].get<double>(), spec[2].get<double>()};
    const bool valid = (d.distribution == "uniform" && d.p1 < d.p2) ||
                       (d.distribution == "loguniform" && 0 < d.p1 && d.p1 < d.p2) ||
                       (d.distribution == "normal" && d.p2 >= 0);
    if (!valid) random.fail(key, message);
    axis.paths.push_back(path + "." + key);
    specs.push_back(d);
  }
  std::mt19937_64 rng(static_cast<uint64_t>(seed));
  for (long long i = 0; i < count; ++i) {
    std::vector<Json> values;
    for (const Draw& d : specs) values.push_back(draw(rng, d.distribution, d.p1, d.p2));
    axis.points.push_back(std::move(values));
  }
  return axis;
}

// The values of a plain axis or of one member of a zip group.
std::vector<Json> listed_values(const ConfigReader& where, const std::string& key,
                                const Json& spec) {
  std::vector<Json> values;
  if (spec.is_array()) {
    values = spec.get<std::vector<Json>>();
  } else if (spec.is_object() && spec.size() == 1 && spec.contains("range")) {
    values = range_values(where, key, spec);
  } else if (spec.is_object() && spec.size() == 1 && spec.contains("linspace")) {
    values = linspace_values(where, key, spec);
  } else {
    where.fail(key, kAccepted);
  }
  if (values.empty()) where.fail(key, "the axis has no values");
  return values;
}

SweepAxis read_axis(ConfigReader& axes, const std::string& path, const Json& spec) {
  axes.accept(path);
  if (spec.is_object() && spec.contains("random")) return random_axis(axes, path);
  SweepAxis axis;
  axis.paths = {path};
  for (Json& v : listed_values(axes, path, spec)) axis.points.push_back({std::move(v)});
  return axis;
}

SweepAxis zip_group(ConfigReader group, const Json& members) {
  SweepAxis axis;
  if (members.empty()) {  // (the reader has checked that it is an object)
    throw InputError(fmt::format("{}: {} = {{}}: expected an object of config path -> values",
                                 group.origin().source_of(group.path()), group.path()));
  }
  std::vector<std::vector<Json>> columns;
  for (const auto& [path, spec] : members.items()) {
    group.accept(path);
    axis.paths.push_back(path);
    columns.push_back(listed_values(group, path, spec));
    if (columns.back().size() != columns.front().size()) {
      group.fail(path, fmt::format("a zip group's lists must have equal lengths ({} has {})",
                                   axis.paths.front(), columns.front().size()));
    }
  }
  for (size_t i = 0; i < columns.front().size(); ++i) {
    std::vector<Json> values;
    for (const auto& column : columns) values.push_back(column[i]);
    axis.points.push_back(std::move(values));
  }
  return axis;
}

SweepAxis cli_axis(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size()) {
    throw InputError(fmt::format("--sweep {}: expected path.to.key=v1,v2,...", assignment));
  }
  SweepAxis axis;
  axis.paths = {assignment.substr(0, eq)};
  const std::string list = assignment.substr(eq + 1);
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    if (item.empty()) throw InputError(fmt::format("--sweep {}: empty value", assignment));
    axis.points.push_back({parse_value(item)});
    start = comma + 1;
  }
  return axis;
}

// A --sweep axis replaces the config's own axis on the same path (the command line overrides the
// file), except an axis of several paths (a zip group, a random axis), whose paths vary together;
// a path inside a swept one, or around it, is refused.
void add_cli_axis(SweepSpec& spec, SweepAxis axis, const std::string& assignment) {
  const std::string path = axis.paths.front();
  const auto inside = [](const std::string& a, const std::string& b) {
    return a.rfind(b + ".", 0) == 0;
  };
  for (SweepAxis& existing : spec.axes) {
    for (const std::string& swept : existing.paths) {
      if (inside(path, swept) || inside(swept, path)) {
        throw InputError(
            fmt::format("--sweep {}: {} overlaps the swept path {}", assignment, path, swept));
      }
    }
    if (std::find(existing.paths.begin(), existing.paths.end(), path) == existing.paths.end()) {
      continue;
    }
    if (existing.paths.size() > 1) {
      throw InputError(fmt::format(
          "--sweep {}: {} is swept together with {} by the config's {}; change it there",
          assignment, path, fmt::join(existing.paths, ", "),
          existing.random ? "random axis" : "sweep.zip group"));
    }
    existing = std::move(axis);
    return;
  }
  spec.axes.push_back(std::move(axis));
}

}  // namespace

size_t SweepSpec::size() const {
  size_t n = 1;
  for (const auto& axis : axes) n *= axis.points.size();
  return n;
}

std::vector<std::string> SweepSpec::paths() const {
  std::vector<std::string> out;
  for (const auto& axis : axes) out.insert(out.end(), axis.paths.begin(), axis.paths.end());
  return out;
}

std::vector<SweepOverride> SweepSpec::point(size_t index) const {
  std::vector<size_t> digits(axes.size());
  for (size_t a = axes.size(); a-- > 0;) {
    digits[a] = index % axes[a].points.size();
    index /= axes[a].points.size();
  }
  std::vector<SweepOverride> out;
  for (size_t a = 0; a < axes.size(); ++a) {
    for (size_t p = 0; p < axes[a].paths.size(); ++p) {
      out.push_back({axes[a].paths[p], axes[a].points[digits[a]][p]});
    }
  }
  return out;
}

Json SweepSpec::to_json() const {
  Json json_axes = Json::array();
  for (const auto& axis : axes) {
    json_axes.push_back({{"paths", axis.paths}, {"points", axis.points}, {"random", axis.random}});
  }
  return {{"command", command}, {"axes", json_axes},        {"group_by", group_by},
          {"metrics", metrics}, {"timeseries", timeseries}, {"size", size()}};
}

SweepSpec SweepSpec::from_json(const Json& json) {
  SweepSpec spec;
  spec.command = json.at("command").get<std::string>();
  for (const Json& a : json.at("axes")) {
    spec.axes.push_back({a.at("paths").get<std::vector<std::string>>(),
                         a.at("points").get<std::vector<std::vector<Json>>>(),
                         a.at("random").get<bool>()});
  }
  spec.group_by = json.at("group_by").get<std::vector<std::string>>();
  spec.metrics = json.at("metrics").get<std::vector<std::string>>();
  spec.timeseries = json.at("timeseries").get<bool>();
  return spec;
}

SweepSpec read_sweep(ConfigDocument& doc, const std::vector<std::string>& cli_axes) {
  SweepSpec spec;
  const bool trains = doc.root.contains("agent") || doc.root.contains("train");
  {
    ConfigReader sweep = doc.reader("sweep");
    spec.command = sweep.string("command", trains ? "run" : "simulate", {"run", "simulate"});
    spec.timeseries = sweep.boolean("timeseries", true);
    ConfigReader axes = sweep.child("axes");
    const Json axes_json = sweep.raw("axes");
    for (const auto& [path, values] : axes_json.items()) {
      spec.axes.push_back(read_axis(axes, path, values));
    }
    axes.done();
    if (sweep.has("zip")) {
      Json& zip = sweep.raw("zip");
      if (zip.is_object()) {
        spec.axes.push_back(zip_group(ConfigReader(&zip, "sweep.zip", doc.origin), zip));
      } else if (zip.is_array()) {
        for (size_t g = 0; g < zip.size(); ++g) {
          ConfigReader group(&zip[g], fmt::format("sweep.zip.{}", g), doc.origin);
          spec.axes.push_back(zip_group(group, zip[g]));
        }
      } else {
        sweep.fail("zip", "expected an object (path -> values) or a list of them");
      }
    }
    const std::vector<std::string> file_paths = spec.paths();
    for (size_t i = 0; i < file_paths.size(); ++i) {
      if (std::find(file_paths.begin(), file_paths.begin() + i, file_paths[i]) !=
          file_paths.begin() + i) {
        sweep.fail(sweep.has("zip") ? "zip" : "axes",
                   fmt::format("\"{}\" is swept twice; give each path one axis", file_paths[i]));
      }
    }
    for (const auto& assignment : cli_axes) add_cli_axis(spec, cli_axis(assignment), assignment);
    std::vector<std::string> defaults;
    for (const auto& path : spec.paths()) {
      if (path != "seed") defaults.push_back(path);
    }
    ConfigReader report = sweep.child("report");
    spec.group_by = report.strings("group_by", defaults);
    const std::vector<std::string> swept = spec.paths();
    for (const auto& path : spec.group_by) {
      if (std::find(swept.begin(), swept.end(), path) == swept.end()) {
        report.fail("group_by", fmt::format("\"{}\" is not a swept path; swept are: {}", path,
                                            fmt::join(swept, ", ")));
      }
    }
    spec.metrics = report.strings("metrics", std::vector<std::string>{});
    report.done();
    sweep.done();
    if (spec.axes.empty()) {
      sweep.fail("axes", "a sweep needs at least one axis (sweep.axes, sweep.zip or --sweep)");
    }
  }
  doc.root.erase("sweep");
  return spec;
}

Json point_config(const Json& base, const std::vector<SweepOverride>& overrides) {
  Json config = base;
  for (const auto& o : overrides) set_at_path(config, o.path, o.value, "sweep " + o.path);
  return config;
}

}  // namespace guidedrl
