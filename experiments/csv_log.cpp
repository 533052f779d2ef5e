#include "experiments/csv_log.h"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/files.h"
#include "experiments/csv_text.h"

namespace guidedrl {

CsvLog::CsvLog(std::string path, std::vector<std::string> columns,
               std::vector<std::string> preamble)
    : path_(std::move(path)), columns_(std::move(columns)) {
  std::string head;
  for (const auto& line : preamble) head += line + "\n";
  write_file_atomic(path_, head + csv_line(columns_));
  out_.open(path_, std::ios::app);
}

std::string CsvLog::kept_on_resume(const std::string& path, const std::vector<std::string>& columns,
                                   size_t preamble_lines, size_t keep_rows) {
  // A log that lost rows or belongs to another run would resume to a run whose record of its
  // training is silently incomplete.
  const std::string remedy = "restore it, or start the run afresh in another --out";
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: missing; --resume needs it ({})", path, remedy));
  std::string header = csv_line(columns);
  header.pop_back();  // its newline
  const auto shortened = [](const std::string& text) {
    return text.size() > 60 ? text.substr(0, 60) + "..." : text;
  };
  std::string kept, line;
  size_t lines = 0;
  for (; lines < preamble_lines + 1 + keep_rows && std::getline(in, line); ++lines) {
    if (lines == preamble_lines && line != header) {
      throw InputError(fmt::format("{}:{}: \"{}\" where the header \"{}\" belongs ({})", path,
                                   lines + 1, shortened(line), shortened(header), remedy));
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
