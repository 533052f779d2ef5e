#include "experiments/sweep/sweep_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "core/config.h"
#include "core/error.h"
#include "core/files.h"
#include "experiments/csv_text.h"
#include "experiments/sweep/run_outcomes.h"

namespace guidedrl {

namespace {

using Metrics = std::map<std::string, double>;

const std::vector<std::string> kRunMetrics = {
    "training.max_train_peak_abs_acceleration", "training.episodes_exceeding_uncontrolled_peak",
    "test.*.peak_abs_acceleration", "test.*.rms_abs_acceleration", "test.*.rms_force",
    "test.*.ratio_to_lqr.rms_abs_acceleration",
    // only where runs have a `safety` block
    "safety.episodes_exceeding_limit", "safety.supervised_step_fraction", "wall_seconds"};
const std::vector<std::string> kSimulateMetrics = {
    "peak_abs_acceleration",         "rms_abs_acceleration",         "peak_displacement",
    "reduces_peak_abs_acceleration", "reduces_rms_abs_acceleration", "true_closed_loop.stable"};

struct PointResult {
  std::vector<std::string> overrides;  // cell text, in spec.paths() order
  std::string status;                  // ok, diverged, failed, interrupted, missing
  Metrics metrics;
  Json closed_loop;  // simulate points of linear priors
};

std::string number_text(double v) { return fmt::format("{:.6g}", v); }

// A sweep's report is written while runs are unfinished: a missing or half-written file is null.
Json read_json_or_null(const std::string& path) {
  try {
    return read_json_file(path);
  } catch (const InputError&) {
    return nullptr;
  }
}

void flatten(const Json& json, const std::string& prefix, Metrics& out) {
  for (const auto& [key, value] : json.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object()) {
      flatten(value, name, out);
    } else if (value.is_number()) {
      out[name] = value.get<double>();
    } else if (value.is_boolean()) {
      out[name] = value.get<bool>() ? 1.0 : 0.0;
    }
  }
}

const Json* find_path(const Json& json, const std::string& path) {
  const Json* node = &json;
  size_t start = 0;
  while (start <= path.size()) {
    const size_t dot = std::min(path.find('.', start), path.size());
    const std::string key = path.substr(start, dot - start);
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
    start = dot + 1;
  }
  return node;
}

std::optional<double> number_at(const Json& json, const std::string& path) {
  const Json* v = find_path(json, path);
  return v != nullptr && v->is_number() ? std::optional<double>(v->get<double>()) : std::nullopt;
}

// How far the prior's assumed model is from the plant: natural-frequency error (relative) and
// damping-ratio difference, when the config has both models.
void add_mismatch(const Json& config, Metrics& out) {
  const auto m = number_at(config, "env.mass"), c = number_at(config, "env.damping"),
             k = number_at(config, "env.stiffness");
  const auto ma = number_at(config, "prior.assumed_model.mass"),
             ca = number_at(config, "prior.assumed_model.damping"),
             ka = number_at(config, "prior.assumed_model.stiffness");
  if (!m || !c || !k || !ma || !ca || !ka || *k * *m <= 0 || *ka * *ma <= 0) return;
  out["mismatch.frequency_error"] = std::sqrt((*ka / *ma) / (*k / *m)) - 1.0;
  out["mismatch.damping_ratio_error"] =
      *ca / (2.0 * std::sqrt(*ka * *ma)) - *c / (2.0 * std::sqrt(*k * *m));
}

PointResult collect(const SweepPlan& plan, size_t index) {
  PointResult point;
  for (const auto& o : plan.spec().point(index)) point.overrides.push_back(cell_text(o.value));
  const std::string dir = plan.run_directory(index);
  const bool simulate = plan.spec().command == "simulate";
  const Json result = read_json_or_null(dir + (simulate ? "/metrics.json" : "/summary.json"));
  if (result.is_null()) {
    const RunOutcome outcome = read_outcome(plan, index);
    point.status = outcome.exit_status < 0 ? "missing"
                   : outcome.interrupted() ? "interrupted"
                                           : "failed";
    return point;
  }
  point.status = result.value("status", "failed");
  flatten(result, "", point.metrics);
  if (simulate) {
    const bool ok = point.status == "ok";
    for (const char* key : {"peak_abs_acceleration", "rms_abs_acceleration"}) {
      const auto v = number_at(result, key);
      const auto u = number_at(result, std::string("uncontrolled.") + key);
      // A diverged point reduces nothing, even where its peaks are NaN (null) and so absent.
      if (!ok || (v && u)) point.metrics[std::string("reduces_") + key] = ok && *v < *u ? 1.0 : 0.0;
    }
    if (result.contains("true_closed_loop")) point.closed_loop = result["true_closed_loop"];
  }
  const Json config = read_json_or_null(dir + "/config.json");
  if (!config.is_null()) add_mismatch(config, point.metrics);
  return point;
}

// Does `name` match `pattern`, where '*' stands for one path segment?
bool matches(const std::string& pattern, const std::string& name) {
  size_t p = 0, n = 0;
  while (p < pattern.size() && n <= name.size()) {
    if (pattern[p] == '*') {
      const size_t end = name.find('.', n);
      n = end == std::string::npos ? name.size() : end;
      ++p;
    } else {
      if (n >= name.size() || pattern[p] != name[n]) return false;
      ++p;
      ++n;
    }
  }
  return p == pattern.size() && n == name.size();
}

struct Stats {
  size_t count = 0;
  double mean = 0.0, std = 0.0;
};

Stats stats_of(const std::vector<double>& values) {
  Stats s;
  s.count = values.size();
  if (values.empty()) return s;
  for (double v : values) s.mean += v;
  s.mean /= values.size();
  if (values.size() > 1) {
    double sum = 0.0;
    for (double v : values) sum += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(sum / (values.size() - 1));  // sample std over seeds
  }
  return s;
}

std::string eigenvalues_text(const Json& eigenvalues) {
  std::string text;
  for (const Json& pair : eigenvalues) {
    if (!text.empty()) text += "; ";
    text += fmt::format("{:.4g}{:+.4g}i", pair[0].get<double>(), pair[1].get<double>());
  }
  return text;
}

}  // namespace

std::string write_report(const SweepPlan& plan) {
  const SweepSpec& spec = plan.spec();
  const std::vector<std::string> paths = spec.paths();
  std::vector<PointResult> points;
  std::set<std::string> metric_names;
  for (size_t i = 0; i < plan.size(); ++i) {
    points.push_back(collect(plan, i));
    for (const auto& [name, value] : points.back().metrics) metric_names.insert(name);
  }
  // A metric that echoes a swept value (e.g. the prior's alpha) is already an override column.
  for (const auto& path : paths) metric_names.erase(path);
  const std::vector<std::string> metrics(metric_names.begin(), metric_names.end());

  // results.csv: one row per point.
  std::vector<std::string> header = {"id"};
  header.insert(header.end(), paths.begin(), paths.end());
  header.push_back("status");
  header.insert(header.end(), metrics.begin(), metrics.end());
  std::string results = csv_line(header);
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<std::string> row = {plan.run_id(i)};
    row.insert(row.end(), points[i].overrides.begin(), points[i].overrides.end());
    row.push_back(points[i].status);
    for (const auto& name : metrics) {
      const auto it = points[i].metrics.find(name);
      row.push_back(it == points[i].metrics.end() ? "" : number_text(it->second));
    }
    results += csv_line(row);
  }
  write_file_atomic(plan.directory() + "/results.csv", results);

  // Groups, in order of first appearance.
  std::vector<size_t> group_columns;
  for (const auto& g : spec.group_by) {
    for (size_t c = 0; c < paths.size(); ++c) {
      if (paths[c] == g) group_columns.push_back(c);
    }
  }
  std::vector<std::vector<std::string>> group_keys;
  std::map<std::vector<std::string>, std::vector<size_t>> members;
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<std::string> key;
    for (size_t c : group_columns) key.push_back(points[i].overrides[c]);
    if (members[key].empty()) group_keys.push_back(key);
    members[key].push_back(i);
  }
  std::vector<std::string> group_names;
  for (size_t c : group_columns) group_names.push_back(paths[c]);

  std::vector<std::string> shown;
  for (const auto& pattern : spec.metrics.empty()
                                 ? (spec.command == "run" ? kRunMetrics : kSimulateMetrics)
                                 : spec.metrics) {
    for (const auto& name : metrics) {
      if (matches(pattern, name)) shown.push_back(name);
    }
  }

  // A pattern of the config's own that matches nothing is most likely a typo; the points' names
  // are known only once they ran, so it is reported here rather than refused with the spec.
  std::vector<std::string> unmatched;
  for (const auto& pattern : spec.metrics) {
    const bool any = std::any_of(metrics.begin(), metrics.end(),
                                 [&](const std::string& name) { return matches(pattern, name); });
    if (any || metrics.empty()) continue;
    const std::string near = nearest_name(pattern, metrics);
    unmatched.push_back(
        fmt::format("\"{}\"{}", pattern, near.empty() ? "" : " (did you mean \"" + near + "\"?)"));
  }
  if (!unmatched.empty()) {
    std::fprintf(stderr,
                 "guidedrl: warning: sweep.report.metrics: %s match no metric of the runs; the "
                 "names are the columns of %s/results.csv\n",
                 fmt::format("{}", fmt::join(unmatched, ", ")).c_str(), plan.directory().c_str());
  }

  std::vector<std::string> table_header = group_names;
  for (const char* c : {"runs", "ok", "diverged", "failed", "unfinished"})
    table_header.push_back(c);
  for (const auto& name : metrics) {
    table_header.push_back(name + "_mean");
    table_header.push_back(name + "_std");
  }
  std::string table_csv = csv_line(table_header);
  std::string md = fmt::format(
      "# Sweep {}\n\n{} points ({}), grouped by {}; mean ± std over "
      "the group's runs.\n\n",
      plan.directory(), points.size(), spec.command,
      group_names.empty() ? "nothing" : fmt::format("{}", fmt::join(group_names, ", ")));
  if (!unmatched.empty()) {
    md += fmt::format("`report.metrics` entries that match no metric: {}.\n\n",
                      fmt::join(unmatched, ", "));
  }
  std::vector<std::string> md_header = group_names;
  for (const char* c : {"runs", "ok", "diverged", "failed"}) md_header.push_back(c);
  md_header.insert(md_header.end(), shown.begin(), shown.end());
  md += "| " + fmt::format("{}", fmt::join(md_header, " | ")) + " |\n|";
  for (size_t c = 0; c < md_header.size(); ++c) md += "---|";
  md += "\n";
  for (const auto& key : group_keys) {
    const std::vector<size_t>& rows = members[key];
    std::map<std::string, size_t> counts;
    for (size_t i : rows) ++counts[points[i].status];
    // An interrupted run is unfinished, not failed: --resume continues it.
    const size_t unfinished = counts["missing"] + counts["interrupted"];
    const size_t failed = rows.size() - counts["ok"] - counts["diverged"] - unfinished;
    std::vector<std::string> csv_row = key;
    std::vector<std::string> md_row = key;
    for (size_t n : {rows.size(), counts["ok"], counts["diverged"], failed, unfinished}) {
      csv_row.push_back(std::to_string(n));
    }
    for (size_t n : {rows.size(), counts["ok"], counts["diverged"], failed}) {
      md_row.push_back(std::to_string(n));
    }
    std::map<std::string, Stats> group_stats;
    for (const auto& name : metrics) {
      std::vector<double> values;
      for (size_t i : rows) {
        const auto it = points[i].metrics.find(name);
        if (it != points[i].metrics.end() && std::isfinite(it->second))
          values.push_back(it->second);
      }
      const Stats s = stats_of(values);
      group_stats[name] = s;
      csv_row.push_back(s.count ? number_text(s.mean) : "");
      csv_row.push_back(s.count ? number_text(s.std) : "");
    }
    for (const auto& name : shown) {
      const Stats& s = group_stats[name];
      md_row.push_back(s.count == 0   ? "–"
                       : s.count == 1 ? fmt::format("{:.4g}", s.mean)
                                      : fmt::format("{:.4g} ± {:.2g}", s.mean, s.std));
    }
    table_csv += csv_line(csv_row);
    md += "| " + fmt::format("{}", fmt::join(md_row, " | ")) + " |\n";
  }
  write_file_atomic(plan.directory() + "/table.csv", table_csv);

  // Points whose true closed loop is unstable (simulate sweeps of linear priors).
  std::vector<size_t> unstable;
  bool any_closed_loop = false;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].closed_loop.is_object()) continue;
    any_closed_loop = true;
    if (!points[i].closed_loop.value("stable", true)) unstable.push_back(i);
  }
  if (any_closed_loop) {
    std::vector<std::string> unstable_header = {"id"};
    unstable_header.insert(unstable_header.end(), paths.begin(), paths.end());
    for (const char* c : {"spectral_radius", "eigenvalues"}) unstable_header.push_back(c);
    std::string unstable_csv = csv_line(unstable_header);
    md += fmt::format(
        "\n## Destabilising points\n\n{} of {} points make the true closed loop "
        "unstable (spectral radius of the sampled loop >= 1).\n",
        unstable.size(), points.size());
    for (size_t n = 0; n < unstable.size(); ++n) {
      const PointResult& p = points[unstable[n]];
      std::vector<std::string> row = {plan.run_id(unstable[n])};
      row.insert(row.end(), p.overrides.begin(), p.overrides.end());
      row.push_back(number_text(p.closed_loop["spectral_radius"].get<double>()));
      row.push_back(eigenvalues_text(p.closed_loop["eigenvalues"]));
      unstable_csv += csv_line(row);
      if (n < 20) {
        md += fmt::format("- {}: {} → |z|max {:.4g}, z = {}\n", plan.run_id(unstable[n]),
                          fmt::join(p.overrides, ", "),
                          p.closed_loop["spectral_radius"].get<double>(),
                          eigenvalues_text(p.closed_loop["eigenvalues"]));
      }
    }
    if (unstable.size() > 20)
      md += fmt::format("- … {} more in unstable.csv\n", unstable.size() - 20);
    write_file_atomic(plan.directory() + "/unstable.csv", unstable_csv);
  }
  write_file_atomic(plan.directory() + "/table.md", md);
  return md;
}

}  // namespace guidedrl
