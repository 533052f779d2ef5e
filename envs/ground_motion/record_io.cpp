#include "envs/ground_motion/record_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

#include "core/error.h"

namespace guidedrl {

namespace {

constexpr double kStandardGravity = 9.80665;  // [m/s^2]

bool parse_number(const std::string& cell, double* value) {
  const char* begin = cell.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  *value = std::strtod(begin, &end);
  if (end == begin) return false;
  while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
  return *end == '\0' && std::isfinite(*value);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(cell);
  return cells;
}

std::string upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

std::ifstream open_record(const std::string& path) {
  const std::string refusal = input_file_refusal(path, kMaxRecordFileBytes);
  if (!refusal.empty()) throw InputError(path + ": " + refusal);
  std::ifstream in(path);
  if (!in) throw InputError(path + ": ground-motion record not found or not readable");
  return in;
}

// Metres per second squared per unit of an AT2 header ("UNITS OF G").
double at2_unit_scale(const std::string& path, const std::string& header) {
  static const std::vector<std::pair<std::string, double>> units = {
      {"G", kStandardGravity}, {"CM/S/S", 0.01}, {"CM/S^2", 0.01}, {"CM/SEC/SEC", 0.01},
      {"GAL", 0.01},           {"M/S/S", 1.0},   {"M/S^2", 1.0},   {"M/SEC/SEC", 1.0},
      {"MM/S/S", 0.001},       {"MM/S^2", 0.001}};
  std::vector<std::string> names;
  for (const auto& unit : units) names.push_back(unit.first);
  const std::string accepted = fmt::format("{}", fmt::join(names, ", "));
  const std::string text = upper(header);
  if (text.find("VELOCITY") != std::string::npos ||
      text.find("DISPLACEMENT") != std::string::npos) {
    throw InputError(
        fmt::format("{}:3: \"{}\" is not an acceleration record", path, excerpt(header)));
  }
  const size_t at = text.find("UNITS OF");
  if (at == std::string::npos) {
    throw InputError(
        fmt::format("{}:3: \"{}\" names no units; expected \"... UNITS OF <unit>\" "
                    "with one of {}",
                    path, excerpt(header), accepted));
  }
  std::istringstream rest(text.substr(at + 8));
  std::string unit;
  rest >> unit;
  while (!unit.empty() && (unit.back() == ',' || unit.back() == '.')) unit.pop_back();
  for (const auto& known : units) {
    if (known.first == unit) return known.second;
  }
  throw InputError(
      fmt::format("{}:3: unknown unit \"{}\"; accepted units: {}", path, excerpt(unit), accepted));
}

// NPTS and DT from the 4th header line, in the NGA-West2 layout "NPTS=   5372, DT=   .0100 SEC"
// or the older "  5372    .0100    NPTS, DT".
std::pair<long, double> at2_size(const std::string& path, const std::string& header) {
  const std::string text = upper(header);
  const size_t npts = text.find("NPTS=");
  const size_t dt = text.find("DT=");
  char* end = nullptr;
  long count = -1;
  double period = -1.0;
  if (npts != std::string::npos && dt != std::string::npos) {
    count = std::strtol(text.c_str() + npts + 5, &end, 10);
    period = std::strtod(text.c_str() + dt + 3, &end);
  } else if (text.find("NPTS") != std::string::npos) {
    count = std::strtol(text.c_str(), &end, 10);
    period = std::strtod(end, &end);
  }
  if (count < 2 || !(period > 0.0) || !std::isfinite(period)) {
    throw InputError(
        fmt::format("{}:4: \"{}\": expected \"NPTS= n, DT= x SEC\" (or \"n x NPTS, "
                    "DT\") with n >= 2 and x > 0",
                    path, excerpt(header)));
  }
  if (count > kMaxRecordSamples) {
    throw InputError(fmt::format("{}:4: \"{}\": NPTS is more than {:g} samples", path,
                                 excerpt(header), kMaxRecordSamples));
  }
  return {count, period};
}

}  // namespace

std::optional<RecordFormat> record_format_from_extension(const std::string& path) {
  const std::string extension = upper(std::filesystem::path(path).extension().string());
  if (extension == ".CSV") return RecordFormat::kCsv;
  if (extension == ".AT2") return RecordFormat::kAt2;
  return std::nullopt;
}

GroundMotionRecord read_csv_record(const std::string& path, std::optional<double> dt) {
  std::ifstream in = open_record(path);
  GroundMotionRecord record;
  record.name = std::filesystem::path(path).stem().string();
  std::vector<double> times;
  std::vector<size_t> time_lines;  // each time sample's line, for messages
  std::string line;
  size_t line_number = 0;
  size_t columns = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const auto cells = split(line);
    double first = 0.0;
    if (columns == 0 && !parse_number(cells[0], &first)) {
      // A header line: time and acceleration columns, or one acceleration column.
      columns = cells.size();
      if (columns > 2) {
        throw InputError(fmt::format("{}:{}: expected 1 or 2 columns", path, line_number));
      }
      continue;
    }
    if (columns == 0) columns = cells.size();
    if (cells.size() != columns) {
      throw InputError(fmt::format("{}:{}: expected {} columns, found {}", path, line_number,
                                   columns, cells.size()));
    }
    std::vector<double> values(cells.size());
    for (size_t c = 0; c < cells.size(); ++c) {
      if (!parse_number(cells[c], &values[c])) {
        throw InputError(
            fmt::format("{}:{}: \"{}\" is not a number", path, line_number, excerpt(cells[c])));
      }
    }
    if (columns == 2) {
      times.push_back(values[0]);
      time_lines.push_back(line_number);
    }
    record.accel.push_back(values.back());
    if (record.accel.size() > kMaxRecordSamples) {
      throw InputError(
          fmt::format("{}:{}: more than {:g} samples", path, line_number, kMaxRecordSamples));
    }
  }
  if (record.accel.size() < 2) {
    throw InputError(path + ": empty record (needs at least 2 samples)");
  }
  if (columns == 2) {
    record.dt = (times.back() - times.front()) / (times.size() - 1);
    if (!(record.dt > 0)) throw InputError(path + ": time column must increase");
    // Steps are checked against the median step, which one bad step cannot move (the mean
    // would, and make the first steps look wrong instead of the bad one).
    std::vector<double> steps(times.size() - 1);
    for (size_t i = 1; i < times.size(); ++i) steps[i - 1] = times[i] - times[i - 1];
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double typical = sorted[sorted.size() / 2];
    for (size_t i = 0; i < steps.size(); ++i) {
      if (std::abs(steps[i] - typical) > 1e-6 * std::abs(typical) + 1e-9) {
        throw InputError(fmt::format(
            "{}:{}: non-uniform time column: step {:.6g} s from the sample before, the median "
            "step {:.6g} s; resample the record to a uniform period",
            path, time_lines[i + 1], steps[i], typical));
      }
    }
    if (dt && std::abs(*dt - record.dt) > 1e-6 * record.dt) {
      throw InputError(
          fmt::format("{}: the time column has period {} s, but dt = {} s was given; "
                      "remove dt (it is for one-column records)",
                      path, record.dt, *dt));
    }
  } else {
    if (!dt) {
      throw InputError(path + ": one-column record needs its sample period (ground_motion.dt)");
    }
    record.dt = *dt;
  }
  return record;
}

GroundMotionRecord read_at2_record(const std::string& path) {
  std::ifstream in = open_record(path);
  std::string header[4];
  for (int i = 0; i < 4; ++i) {
    if (!std::getline(in, header[i])) {
      throw InputError(
          fmt::format("{}: only {} lines; an AT2 record has a 4-line header", path, i));
    }
    if (!header[i].empty() && header[i].back() == '\r') header[i].pop_back();
  }
  const double scale = at2_unit_scale(path, header[2]);
  const auto [count, dt] = at2_size(path, header[3]);

  GroundMotionRecord record;
  record.name = std::filesystem::path(path).stem().string();
  record.dt = dt;
  // Each value takes at least two bytes (a digit and a separator): a short file claiming a large
  // NPTS reserves no more than it can hold.
  record.accel.reserve(
      std::min(static_cast<size_t>(count), std::filesystem::file_size(path) / 2 + 1));
  std::string line;
  for (size_t line_number = 5; std::getline(in, line); ++line_number) {
    // strtod in a loop also splits fixed-width fields that touch ("1.0E-03-2.0E-03").
    const char* p = line.c_str();
    while (true) {
      while (std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (*p == '\0') break;
      char* end = nullptr;
      const double value = std::strtod(p, &end);
      if (end == p || !std::isfinite(value)) {
        throw InputError(fmt::format("{}:{}: \"{}\" is not a number", path, line_number,
                                     std::string(p).substr(0, 20)));
      }
      record.accel.push_back(value * scale);
      p = end;
    }
  }
  const long found = static_cast<long>(record.accel.size());
  if (found != count) {
    throw InputError(fmt::format("{}: the header says NPTS = {}, but the file holds {} values{}",
                                 path, count, found, found < count ? " (truncated file?)" : ""));
  }
  return record;
}

std::shared_ptr<const GroundMotionRecord> load_record(const std::string& path, RecordFormat format,
                                                      std::optional<double> dt) {
  using Key = std::tuple<std::string, RecordFormat, std::optional<double>>;
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const GroundMotionRecord>> cache;
  const Key key{path, format, dt};
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  auto record = std::make_shared<const GroundMotionRecord>(
      format == RecordFormat::kAt2 ? read_at2_record(path) : read_csv_record(path, dt));
  std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, std::move(record)).first->second;
}

}  // namespace guidedrl
