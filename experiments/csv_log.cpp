#include "experiments/csv_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/files.h"
#include "experiments/csv_text.h"

namespace guidedrl {

namespace {

bool is_number(const std::string& cell) {
  char* end = nullptr;
  std::strtod(cell.c_str(), &end);
  return end != cell.c_str() && *end == '\0';
}

// Why `line`, row `row` (from 1) of a log, breaks `rules`; "" when it keeps them.
std::string row_fault(const std::string& line, size_t row, const std::vector<std::string>& columns,
                      const CsvLog::RowRules& rules) {
  const auto cells = csv_cells(line);
  if (!cells || cells->size() != columns.size()) {
    return fmt::format("a row of {} cells where the header has {}", cells ? cells->size() : 0,
                       columns.size());
  }
  for (size_t i = 0; i < columns.size(); ++i) {
    const std::string& cell = (*cells)[i];
    const bool text = std::find(rules.text_columns.begin(), rules.text_columns.end(), columns[i]) !=
                      rules.text_columns.end();
    if (!cell.empty() && !text && !is_number(cell)) {
      return fmt::format("{} = \"{}\" is not a number", columns[i], excerpt(cell));
    }
  }
  if (rules.episode_column && (*cells)[*rules.episode_column] != std::to_string(row)) {
    return fmt::format("episode \"{}\" where episode {} belongs",
                       excerpt((*cells)[*rules.episode_column]), row);
  }
  return "";
}

}  // namespace

CsvLog::CsvLog(std::string path, std::vector<std::string> columns,
               std::vector<std::string> preamble)
    : path_(std::move(path)), columns_(std::move(columns)) {
  std::string head;
  for (const auto& line : preamble) head += line + "\n";
  write_file_atomic(path_, head + csv_line(columns_));
  out_.open(path_, std::ios::app);
}

std::string CsvLog::kept_on_resume(const std::string& path, const std::vector<std::string>& columns,
                                   size_t preamble_lines, size_t keep_rows, const RowRules& rules) {
  // A log that lost rows or belongs to another run would resume to a run whose record of its
  // training is silently incomplete.
  const std::string remedy = "restore it, or start the run afresh in another --out";
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: missing; --resume needs it ({})", path, remedy));
  std::string header = csv_line(columns);
  header.pop_back();  // its newline
  std::string kept, line;
  size_t lines = 0;
  for (; lines < preamble_lines + 1 + keep_rows && std::getline(in, line); ++lines) {
    if (lines == preamble_lines && line != header) {
      throw InputError(fmt::format("{}:{}: \"{}\" where the header \"{}\" belongs ({})", path,
                                   lines + 1, excerpt(line), excerpt(header), remedy));
    }
    if (lines > preamble_lines) {
      const std::string fault = row_fault(line, lines - preamble_lines, columns, rules);
      if (!fault.empty()) {
        throw InputError(fmt::format("{}:{}: {} ({})", path, lines + 1, fault, remedy));
      }
    }
    kept += line + "\n";
  }
  const size_t rows = lines > preamble_lines ? lines - preamble_lines - 1 : 0;
  if (rows < keep_rows) {
    throw InputError(
        fmt::format("{}: {} rows, but the run's last checkpoint is after episode {} ({})", path,
                    rows, keep_rows, remedy));
  }
  return kept;
}

CsvLog CsvLog::reopen(std::string path, std::vector<std::string> columns, const std::string& kept) {
  write_file_atomic(path, kept);
  CsvLog log;
  log.path_ = std::move(path);
  log.columns_ = std::move(columns);
  log.out_.open(log.path_, std::ios::app);
  return log;
}

void CsvLog::append(const std::vector<std::string>& cells) {
  if (cells.size() != columns_.size()) throw std::logic_error(path_ + ": row of wrong width");
  out_ << csv_line(cells);
  out_.flush();
}

}  // namespace guidedrl
