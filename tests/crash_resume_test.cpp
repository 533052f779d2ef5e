// SIGKILL at seeded moments of a tiny run, inside its checkpoint writes too, then --resume: the
// run ends as the uninterrupted one does, and no staging directory of the killed writer is left.
#include <catch2/catch.hpp>
#include <filesystem>
#include <random>

#include "process_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;
namespace fs = std::filesystem;

namespace {

Json crash_config() {
  Json config = tiny_config(4);
  config["train"]["checkpoint_every"] = 1;
  return config;
}

// progress.csv without its wall_seconds cells: what an interruption must not change.
std::vector<std::vector<std::string>> deterministic_rows(const std::string& path) {
  std::istringstream in(read_text(path));
  std::vector<std::vector<std::string>> rows;
  std::string line, cell;
  long wall_column = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream split(line);
    for (long i = 0; std::getline(split, cell, ','); ++i) {
      if (rows.empty() && cell == "wall_seconds") wall_column = i;
      if (i != wall_column) cells.push_back(cell);
    }
    rows.push_back(cells);
  }
  return rows;
}

Json deterministic_summary(const std::string& path) {
  Json summary = read_json(path);
  summary.erase("wall_seconds");
  summary.erase("timing");
  return summary;
}

bool has_staging_leftovers(const std::string& run) {
  std::error_code ignored;
  for (const auto& entry : fs::directory_iterator(run + "/checkpoints", ignored)) {
    if (entry.path().filename().string().find(".partial.") != std::string::npos) return true;
  }
  return false;
}

struct CrashFixture {
  TempDir dir;
  std::string config = dir.file("config.json");
  double straight_seconds = 0;

  CrashFixture() {
    write_text(config, crash_config().dump());
    const auto start = std::chrono::steady_clock::now();
    const CommandResult straight = run_guidedrl("run " + config + " --out " + dir.file("straight"));
    straight_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    REQUIRE(straight.status == 0);
  }

  // Resumes `run` and checks that it ends as the uninterrupted run did.
  void check_resumes_to_straight(const std::string& run) const {
    const CommandResult resumed = run_guidedrl("run " + config + " --out " + run + " --resume");
    INFO(resumed.err);
    REQUIRE(resumed.status == 0);
    CHECK(deterministic_rows(run + "/progress.csv") ==
          deterministic_rows(dir.file("straight/progress.csv")));
    CHECK(deterministic_summary(run + "/summary.json") ==
          deterministic_summary(dir.file("straight/summary.json")));
    CHECK_FALSE(has_staging_leftovers(run));
  }
};

}  // namespace

TEST_CASE("a run killed with SIGKILL at any moment resumes to the uninterrupted result") {
  CrashFixture fixture;
  std::mt19937 random(20261220);
  std::uniform_real_distribution<double> moment(0.05, fixture.straight_seconds);
  for (int kill = 0; kill < 8; ++kill) {
    const std::string run = fixture.dir.file("killed" + std::to_string(kill));
    const double seconds = moment(random);
    INFO("killed after " << seconds << " s of " << fixture.straight_seconds);
    {
      BackgroundRun victim("run " + fixture.config + " --out " + run, run + ".log");
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      victim.kill_now();
    }
    fixture.check_resumes_to_straight(run);
  }
}

TEST_CASE("a run killed inside a checkpoint write resumes, and its staging directory goes") {
  CrashFixture fixture;
  for (const std::string name : {"last", "best"}) {
    const std::string run = fixture.dir.file("killed_in_" + name);
    {
      BackgroundRun victim("run " + fixture.config + " --out " + run, run + ".log",
                           "GUIDEDRL_TEST_CHECKPOINT_DELAY_MS=2000");
      const auto writing = [&] {
        std::error_code ignored;
        for (const auto& entry : fs::directory_iterator(run + "/checkpoints", ignored)) {
          if (entry.path().filename().string().rfind("." + name + ".partial.", 0) == 0) return true;
        }
        return false;
      };
      REQUIRE(wait_until(writing, 60));
      victim.kill_now();
    }
    CHECK(has_staging_leftovers(run));
    fixture.check_resumes_to_straight(run);
  }
}
