// The plot scripts on real run directories: they draw PNG files, and reject bad arguments with
// a message. Skipped with a message where Debian's matplotlib is missing.
#include <catch2/catch.hpp>
#include <filesystem>

#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

bool has_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

std::string script(const std::string& name) {
  return "/usr/bin/python3 " + std::string(GUIDEDRL_SOURCE_DIR) + "/scripts/" + name;
}

bool is_png(const std::string& path) { return read_text(path).rfind("\x89PNG", 0) == 0; }

}  // namespace

TEST_CASE("plot_run and plot_compare draw a run's figures and a seed group's band") {
  if (!has_matplotlib()) {
    WARN("skipped: /usr/bin/python3 has no matplotlib (scripts/setup.sh installs it)");
    return;
  }
  TempDir dir;
  std::vector<std::string> runs;
  for (int seed : {0, 1}) {
    Json config = tiny_config(2);
    config["seed"] = seed;
    write_text(dir.file("config.json"), config.dump());
    runs.push_back(dir.file("run" + std::to_string(seed)));
    REQUIRE(run_guidedrl("run " + dir.file("config.json") + " --out " + runs.back()).status == 0);
  }
  CHECK(std::system((script("plot_run.py") + " " + runs[0] + " >/dev/null").c_str()) == 0);
  CHECK(std::filesystem::exists(runs[0] + "/plots"));
  CHECK_FALSE(std::filesystem::is_empty(runs[0] + "/plots"));

  const std::string figure = dir.file("compare.png");
  const std::string command = script("plot_compare.py") + " " + runs[0] +
                              " --group seeds=" + runs[0] + "," + runs[1] + " --out " + figure +
                              " >/dev/null";
  CHECK(std::system(command.c_str()) == 0);
  CHECK(is_png(figure));

  const std::string bad = shell_output(script("plot_compare.py") + " --group nolabel --out " +
                                       dir.file("x.png") + " 2>&1");
  CHECK(bad.find("--group nolabel: expected LABEL=RUN_DIR") != std::string::npos);
  const std::string missing = shell_output(script("plot_compare.py") + " " + dir.file("nowhere") +
                                           " --out " + dir.file("y.png") + " 2>&1");
  CHECK(missing.find("not a run directory") != std::string::npos);
}
