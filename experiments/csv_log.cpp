#include "experiments/csv_log.h"

#include <sstream>
#include <stdexcept>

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

CsvLog CsvLog::resume(std::string path, std::vector<std::string> columns, size_t preamble_lines,
                      size_t keep_rows) {
  std::ifstream in(path);
  std::string kept, line;
  for (size_t i = 0; i < preamble_lines + 1 + keep_rows && std::getline(in, line); ++i) {
    kept += line + "\n";
  }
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
