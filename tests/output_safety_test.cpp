// What the commands refuse before they write: an --out they would have to delete something to
// use, an unknown command or an out-of-range flag, a changed config on --resume, a corrupt run
// file. Each gives one line naming what is wrong and exit status 2, and destroys nothing.
#include <catch2/catch.hpp>
#include <filesystem>

#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

namespace fs = std::filesystem;

// A config for `simulate` on a built-in record (the tiny run config without its training).
Json simulate_config() {
  Json config = tiny_config(1);
  config["env"]["steps"] = 20;
  for (const char* section : {"agent", "train", "eval", "test"}) config.erase(section);
  return config;
}

void require_one_line_error(const CommandResult& r, const std::string& expected) {
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find(expected) != std::string::npos);
}

}  // namespace

TEST_CASE("an --out directory is replaced only by the command that wrote it") {
  TempDir dir;
  write_text(dir.file("config.json"), simulate_config().dump());
  const std::string simulate = "simulate " + dir.file("config.json") + " --out ";

  SECTION("a second simulate into the same directory replaces the first") {
    REQUIRE(run_guidedrl(simulate + dir.file("out")).status == 0);
    const CommandResult again = run_guidedrl(simulate + dir.file("out"));
    INFO(again.err);
    CHECK(again.status == 0);
    CHECK(fs::exists(dir.file("out/metrics.json")));
  }
  SECTION("a directory holding other files is left alone") {
    fs::create_directory(dir.file("mine"));
    write_text(dir.file("mine/notes.txt"), "keep me");
    require_one_line_error(run_guidedrl(simulate + dir.file("mine")),
                           "is not the output of an earlier `guidedrl simulate`");
    CHECK(read_text(dir.file("mine/notes.txt")) == "keep me");
  }
  SECTION("the output of another command is left alone") {
    REQUIRE(run_guidedrl(simulate + dir.file("out")).status == 0);
    write_text(dir.file("motion.json"),
               R"({"type": "kanai_tajimi", "pga": 3, "dt": 0.02, "duration": 2})");
    require_one_line_error(
        run_guidedrl("ground-motion " + dir.file("motion.json") + " --out " + dir.file("out")),
        "is not the output of an earlier `guidedrl ground-motion`");
    CHECK(fs::exists(dir.file("out/metrics.json")));
  }
  SECTION("a file is not replaced by a directory") {
    write_text(dir.file("record.csv"), "0,0\n");
    require_one_line_error(run_guidedrl(simulate + dir.file("record.csv")),
                           "exists and is not a directory");
    CHECK(read_text(dir.file("record.csv")) == "0,0\n");
    write_text(dir.file("run.json"), tiny_config(1).dump());
    require_one_line_error(
        run_guidedrl("run " + dir.file("run.json") + " --resume --out " + dir.file("record.csv")),
        "exists and is not a directory");
  }
  SECTION("the current directory is not emptied") {
    const CommandResult r =
        run_guidedrl("simulate config.json --out .", "cd " + dir.path() + " &&");
    require_one_line_error(r, "is the current directory");
    CHECK(fs::exists(dir.file("config.json")));
  }
}

TEST_CASE("command-line mistakes give one line naming the word or flag") {
  require_one_line_error(run_guidedrl("trian x.json"), "\"trian\": no such command; commands:");
  require_one_line_error(run_guidedrl("bench updte"), "\"updte\": no such command");
  require_one_line_error(run_guidedrl("--bogus"), "\"--bogus\": unknown option");
  require_one_line_error(run_guidedrl("bench env --seconds nan"),
                         "--seconds: nan: expected a number > 0");
  require_one_line_error(run_guidedrl("ground-motion x.json --out d --count 0"),
                         "--count: 0: expected an integer from 1 to");
  require_one_line_error(run_guidedrl("--threads abc bench env"),
                         "--threads: abc: expected an integer from 1 to 256");
}

TEST_CASE("resume names what changed, and a corrupt run file names the file") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(1).dump());
  const std::string run = "run " + dir.file("config.json") + " --out " + dir.file("run");
  REQUIRE(run_guidedrl(run).status == 0);

  require_one_line_error(run_guidedrl(run + " --resume --set seed=5"), "seed = 3 there, 5 here");
  require_one_line_error(run_guidedrl(run + " --resume --set agent.critic.widths=[16,16,16]"),
                         "agent.critic.widths = [16,16] there, [16,16,16] here");

  fs::remove(dir.file("run/summary.json"));
  write_text(dir.file("run/checkpoints/last/trainer.json"), "{");
  require_one_line_error(run_guidedrl(run + " --resume"), "last/trainer.json:1:");

  write_text(dir.file("run/checkpoints/best/agent/agent.pt"), "not a checkpoint");
  require_one_line_error(run_guidedrl("eval " + dir.file("run") +
                                      " --record builtin:paper_like_test --out " + dir.file("e")),
                         "cannot load the checkpoint");
}
