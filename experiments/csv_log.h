#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace guidedrl {

// An append-only CSV whose rows are flushed as they are written, so a live run can be watched and
// an interrupted one keeps everything up to its last row.
class CsvLog {
 public:
  // Opens `path` fresh with `preamble` lines (e.g. a comment) and the header.
  CsvLog(std::string path, std::vector<std::string> columns,
         std::vector<std::string> preamble = {});
  // Reopens an existing log keeping its preamble, header and the first `keep_rows` rows.
  static CsvLog resume(std::string path, std::vector<std::string> columns, size_t preamble_lines,
                       size_t keep_rows);

  const std::vector<std::string>& columns() const { return columns_; }
  // Cells in column order; empty strings for missing values.
  void append(const std::vector<std::string>& cells);

 private:
  CsvLog() = default;
  std::string path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
};

}  // namespace guidedrl
