#pragma once

// Helpers shared by the tests: temporary directories, the ../shared reference data, InputError
// messages, and running the guidedrl binary as a user would.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/error.h"

namespace guidedrl::testing {

// A fresh directory under the system temp dir, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "guidedrl-test-XXXXXX").string();
    path_ = ::mkdtemp(pattern.data());
  }
  TempDir(const TempDir&) = delete;  // one owner removes the directory
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline Json read_json(const std::string& path) { return Json::parse(read_text(path)); }

// The message of the InputError that `f` throws, or "(accepted)" when it throws none.
inline std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

// The values of one column of a CSV file with a header line (NaN for an empty cell).
inline std::vector<double> csv_column(const std::string& path, const std::string& name) {
  std::istringstream in(read_text(path));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream header(line);
  int index = -1;
  for (int i = 0; std::getline(header, cell, ','); ++i) {
    if (cell == name) index = i;
  }
  if (index < 0) throw std::runtime_error(path + ": no column " + name);
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (int i = 0; std::getline(row, cell, ','); ++i) {
      if (i == index) values.push_back(cell.empty() ? std::nan("") : std::stod(cell));
    }
  }
  return values;
}

// The ../shared reference directory, when present beside the checkout.
inline std::optional<std::string> shared_dir() {
  const std::string dir = GUIDEDRL_SHARED_DIR;
  if (std::filesystem::exists(dir + "/data/paper/ground_accel_test.csv")) return dir;
  return std::nullopt;
}

#define GUIDEDRL_REQUIRE_SHARED(var)                                                       \
  const auto var = ::guidedrl::testing::shared_dir();                                      \
  if (!var) {                                                                              \
    WARN("skipped: ../shared (the paper's reference data) not found beside the checkout"); \
    return;                                                                                \
  }

struct CommandResult {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// What a shell script prints on stdout (for tests that drive a process in the background).
inline std::string shell_output(const std::string& script) {
  FILE* pipe = ::popen(script.c_str(), "r");
  if (pipe == nullptr) return "";
  char buffer[256] = {0};
  std::string output;
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  ::pclose(pipe);
  return output;
}

// Runs `guidedrl ARGS` through the shell (ARGS already quoted as needed), with optional
// environment assignments prefixed ("VAR=value ").
inline CommandResult run_guidedrl(const std::string& args, const std::string& environment = "") {
  TempDir capture;
  const std::string command = environment + " " + GUIDEDRL_BINARY + " " + args + " >" +
                              capture.file("out") + " 2>" + capture.file("err");
  const int raw = std::system(command.c_str());
  CommandResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = read_text(capture.file("out"));
  result.err = read_text(capture.file("err"));
  return result;
}

inline size_t line_count(const std::string& text) {
  size_t lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

}  // namespace guidedrl::testing
