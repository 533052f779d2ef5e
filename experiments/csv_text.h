#pragma once

#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// One CSV line (RFC 4180 quoting where a cell needs it), ending in '\n'.
inline std::string csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    const std::string& cell = cells[i];
    if (cell.find_first_of(",\"\n") == std::string::npos) {
      line += cell;
      continue;
    }
    line += '"';
    for (char c : cell) line += c == '"' ? std::string("\"\"") : std::string(1, c);
    line += '"';
  }
  return line + '\n';
}

// A JSON value as a CSV cell: a string without its quotes, anything else as JSON.
inline std::string cell_text(const Json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

}  // namespace guidedrl
