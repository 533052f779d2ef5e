#pragma once

#include <fstream>
#include <optional>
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
  // What each row of a log must hold: a cell per column, and a number in every non-empty cell
  // but those of `text_columns`; with `episode_column`, the episodes 1, 2, 3, ... there.
  struct RowRules {
    std::optional<size_t> episode_column;
    std::vector<std::string> text_columns;
  };
  // What reopening an existing log for --resume keeps: its preamble, header and first
  // `keep_rows` rows. Throws InputError, naming the file, when it is missing, its header is not
  // `columns`, it has fewer rows, or a kept row breaks `rules`.
  static std::string kept_on_resume(const std::string& path,
                                    const std::vector<std::string>& columns, size_t preamble_lines,
                                    size_t keep_rows, const RowRules& rules);
  // Reopens `path` as `kept` (from kept_on_resume), to append after it.
  static CsvLog reopen(std::string path, std::vector<std::string> columns, const std::string& kept);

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
