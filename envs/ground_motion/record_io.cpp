#include "envs/ground_motion/record_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"

namespace guidedrl {

namespace {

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

}  // namespace

double GroundMotionRecord::pga() const {
  double peak = 0.0;
  for (double a : accel) peak = std::max(peak, std::abs(a));
  return peak;
}

double GroundMotionRecord::rms() const {
  if (accel.empty()) return 0.0;
  double sum = 0.0;
  for (double a : accel) sum += a * a;
  return std::sqrt(sum / accel.size());
}

GroundMotionRecord read_csv_record(const std::string& path, std::optional<double> dt) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": ground-motion record not found or not readable");
  GroundMotionRecord record;
  record.name = std::filesystem::path(path).stem().string();
  std::vector<double> times;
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
      if (columns > 2) throw InputError(fmt::format("{}:{}: expected 1 or 2 columns", path, line_number));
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
        throw InputError(fmt::format("{}:{}: \"{}\" is not a number", path, line_number, cells[c]));
      }
    }
    if (columns == 2) times.push_back(values[0]);
    record.accel.push_back(values.back());
  }
  if (record.accel.size() < 2) {
    throw InputError(path + ": empty record (needs at least 2 samples)");
  }
  if (columns == 2) {
    record.dt = (times.back() - times.front()) / (times.size() - 1);
    if (!(record.dt > 0)) throw InputError(path + ": time column must increase");
    for (size_t i = 1; i < times.size(); ++i) {
      const double step = times[i] - times[i - 1];
      if (std::abs(step - record.dt) > 1e-6 * record.dt + 1e-9) {
        throw InputError(fmt::format(
            "{}: non-uniform time column: step {} between samples {} and {} (expected {}); "
            "resample the record to a uniform period",
            path, step, i - 1, i, record.dt));
      }
    }
  } else {
    if (!dt) {
      throw InputError(path + ": one-column record needs its sample period (ground_motion.dt)");
    }
    record.dt = *dt;
  }
  return record;
}

}  // namespace guidedrl
