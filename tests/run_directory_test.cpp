// What `guidedrl run --out DIR` may do to DIR: refusals that touch nothing, the lock, verified
// checkpoints and logs, and the staging leftovers of killed writers.
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>

#include "process_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// Every file below `directory` with its contents: what must survive a refusal unchanged.
std::map<std::string, std::string> snapshot(const std::string& directory) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(directory)) {
    const std::string name = entry.path().lexically_relative(directory).string();
    if (entry.path().filename() == ".guidedrl-lock") continue;  // the PID of its last holder
    files[name] = entry.is_regular_file() ? read_text(entry.path().string()) : "(directory)";
  }
  return files;
}

// A directory of someone else's files.
void write_decoy(const std::string& directory) {
  fs::create_directories(directory + "/data");
  write_text(directory + "/notes.txt", "not guidedrl's\n");
  write_text(directory + "/data/measurements.csv", "t,a\n0,1\n");
}

struct Refusal {
  std::string err;
  bool untouched = false;
};

// `guidedrl ARGS` in `directory`'s state before and after: it must exit 2 with one line.
Refusal refused(const std::string& args, const std::string& directory) {
  const auto before = snapshot(directory);
  const CommandResult r = run_guidedrl(args);
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(line_count(r.err) == 1);
  return {r.err, snapshot(directory) == before};
}

// A two-seed sweep of the tiny config in DIR/sweep.json; returns `sweep CONFIG --out DIR/sweep`.
std::string two_seed_sweep(const TempDir& dir) {
  Json config = tiny_config(1);
  config["sweep"] = {{"axes", {{"seed", {1, 2}}}}};
  write_text(dir.file("sweep.json"), config.dump());
  return "sweep " + dir.file("sweep.json") + " --out " + dir.file("sweep");
}

std::string resume_args(const TempDir& dir) {
  return "run " + dir.file("config.json") + " --out " + dir.file("run") + " --resume";
}

std::string first_file_in(const std::string& directory) {
  for (const auto& entry : fs::recursive_directory_iterator(directory)) {
    if (entry.is_regular_file() && entry.path().filename() != "manifest.json") {
      return entry.path().string();
    }
  }
  return "";
}

}  // namespace

TEST_CASE(
    "run --resume refuses a directory guidedrl did not write, and touches none of its files") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(1).dump());
  const std::string decoy = dir.file("decoy");
  write_decoy(decoy);
  const Refusal plain =
      refused("run " + dir.file("config.json") + " --out " + decoy + " --resume", dir.path());
  CHECK(plain.untouched);
  CHECK_THAT(plain.err, Contains("is not a guidedrl run") && Contains("nothing was changed"));

  // A config.json beside other files, or one that is not the config given, is no sweep point.
  write_text(decoy + "/config.json", tiny_config(1).dump());
  CHECK(refused("run " + dir.file("config.json") + " --out " + decoy + " --resume", dir.path())
            .untouched);
  fs::remove_all(decoy);
  fs::create_directories(decoy);
  write_text(decoy + "/config.json", tiny_config(3).dump());
  CHECK(refused("run " + dir.file("config.json") + " --out " + decoy + " --resume", dir.path())
            .untouched);

  // Another command's output is not a run either.
  REQUIRE(run_guidedrl("simulate " + dir.file("config.json") + " --out " + dir.file("sim") +
                       " --no-timeseries")
              .status == 0);
  const Refusal simulate = refused(
      "run " + dir.file("config.json") + " --out " + dir.file("sim") + " --resume", dir.path());
  CHECK(simulate.untouched);
  CHECK_THAT(simulate.err, Contains("output of `guidedrl simulate`"));
}

TEST_CASE("a config.json alone, equal to the config given, is a prepared point: it runs") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(1).dump());
  fs::create_directories(dir.file("point"));
  write_text(dir.file("point/config.json"), tiny_config(1).dump());
  const CommandResult r =
      run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("point") + " --resume");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(read_text(dir.file("point/.guidedrl-output")) == "run\n");
  CHECK(read_json(dir.file("point/summary.json"))["status"] == "ok");
}

TEST_CASE("the working directory, those above it, / and the home directory are never an --out") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(1).dump());
  write_text(dir.file("motion.json"), R"({"type": "record", "path": "builtin:paper_like_train"})");
  fs::create_directories(dir.file("home/work"));
  write_decoy(dir.file("home/work"));
  const std::string config = dir.file("config.json");
  const std::string in_work = "cd " + dir.file("home/work") + " && HOME=" + dir.file("home") + " ";
  for (const std::string& out :
       std::vector<std::string>{".", "..", "/", dir.file("home"), dir.file("home/work/")}) {
    for (const std::string& command : std::vector<std::string>{
             "run " + config + " --out " + out, "run " + config + " --out " + out + " --resume",
             "simulate " + config + " --out " + out,
             "sweep " + config + " --out " + out + " --sweep seed=1,2 --resume",
             "ground-motion " + dir.file("motion.json") + " --out " + out}) {
      INFO(command);
      const auto before = snapshot(dir.path());
      const std::string result = shell_output(in_work + GUIDEDRL_BINARY + " " + command +
                                              " 2>&1 >/dev/null; echo \"exit $?\"");
      CHECK_THAT(result, Contains("exit 2"));
      CHECK_THAT(result,
                 Contains("current directory or above it") || Contains("is the home directory"));
      CHECK(snapshot(dir.path()) == before);
    }
  }
}

TEST_CASE("a marked run without a checkpoint starts over if its config matches, else refuses") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(2).dump());
  const std::string straight = dir.file("straight");
  REQUIRE(run_guidedrl("run " + dir.file("config.json") + " --out " + straight).status == 0);

  // As a run killed before its first checkpoint leaves it: its config, partial rows, a log.
  const std::string run = dir.file("run");
  fs::create_directories(run);
  write_text(run + "/.guidedrl-output", "run\n");
  write_text(run + "/progress.csv", read_text(straight + "/progress.csv").substr(0, 40));
  write_text(run + "/notes.txt", "the user's\n");

  CHECK_THAT(refused(resume_args(dir), dir.path()).err, Contains(run + "/config.json is missing"));
  write_text(run + "/config.json", tiny_config(3).dump());
  CHECK_THAT(refused(resume_args(dir), dir.path()).err,
             Contains("train.episodes = 3 there, 2 here"));

  fs::copy_file(straight + "/config.json", run + "/config.json",
                fs::copy_options::overwrite_existing);
  const CommandResult r = run_guidedrl(resume_args(dir));
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(csv_column(run + "/progress.csv", "cost") ==
        csv_column(straight + "/progress.csv", "cost"));
  CHECK(read_text(run + "/notes.txt") == "the user's\n");  // only the run's own files went
}

TEST_CASE("a run with a checkpoint but no config.json is refused, naming it") {
  TempDir dir;
  const std::string run = interrupted_tiny_run(dir);
  fs::remove(run + "/config.json");
  const Refusal r = refused(resume_args(dir), dir.path());
  CHECK(r.untouched);
  CHECK_THAT(r.err, Contains(run + "/config.json is missing"));
}

TEST_CASE("a damaged checkpoint is refused by name before anything loads it") {
  TempDir dir;
  const std::string run = interrupted_tiny_run(dir);
  CHECK(fs::exists(run + "/checkpoints/last/manifest.json"));
  CHECK(fs::exists(run + "/checkpoints/best/manifest.json"));

  // One byte flipped in the last checkpoint's agent.
  const std::string weights = first_file_in(run + "/checkpoints/last/agent");
  REQUIRE(!weights.empty());
  std::string bytes = read_text(weights);
  const std::string original = bytes;
  bytes[bytes.size() / 2] ^= 0x20;
  write_text(weights, bytes);
  const Refusal flipped = refused(resume_args(dir), dir.path());
  CHECK(flipped.untouched);
  // Refused by the loader, or after it by the manifest, whichever the byte upsets.
  CHECK_THAT(flipped.err,
             Contains(run + "/checkpoints/last") && (Contains("damaged checkpoint: agent/") ||
                                                     Contains("cannot load the checkpoint")));
  write_text(weights, original);

  // trainer.json rewritten with other numbers: the manifest no longer matches.
  Json trainer = read_json(run + "/checkpoints/last/trainer.json");
  const std::string trainer_text = read_text(run + "/checkpoints/last/trainer.json");
  trainer["env_steps"] = trainer["env_steps"].get<long>() + 1;
  write_text(run + "/checkpoints/last/trainer.json", trainer.dump(2) + "\n");
  CHECK_THAT(refused(resume_args(dir), dir.path()).err, Contains("trainer.json differs"));
  write_text(run + "/checkpoints/last/trainer.json", trainer_text);

  // A truncated best checkpoint: refused now, not after the remaining episodes.
  const std::string best = first_file_in(run + "/checkpoints/best/agent");
  const std::string best_bytes = read_text(best);
  write_text(best, best_bytes.substr(0, best_bytes.size() / 3));
  CHECK_THAT(refused(resume_args(dir), dir.path()).err,
             Contains(run + "/checkpoints/best: damaged checkpoint"));
  const CommandResult eval =
      run_guidedrl("eval " + run + " --record builtin:paper_like_test --out " + dir.file("e"));
  CHECK(eval.status == 2);
  CHECK_THAT(eval.err, Contains("checkpoints/best") && (Contains("damaged checkpoint") ||
                                                        Contains("cannot load the checkpoint")));
  CHECK_FALSE(fs::exists(dir.file("e")));
  write_text(best, best_bytes);

  // Whole again, the same --resume goes through.
  CHECK(run_guidedrl(resume_args(dir)).status == 0);
}

TEST_CASE("a checkpoint from before manifests loads, and is saved with one") {
  TempDir dir;
  Json config = tiny_config(4);
  config["train"]["checkpoint_every"] = 1;
  write_text(dir.file("config.json"), config.dump());
  const std::string run = dir.file("run");
  {
    BackgroundRun first("run " + dir.file("config.json") + " --out " + run, dir.file("log"));
    REQUIRE(wait_until([&] { return fs::exists(run + "/checkpoints/best/manifest.json"); }, 60));
    first.kill_now();
  }
  REQUIRE(read_json(run + "/checkpoints/last/trainer.json")["episodes_done"].get<int>() < 4);
  for (const char* name : {"last", "best"})
    fs::remove(run + "/checkpoints/" + name + "/manifest.json");
  const CommandResult r = run_guidedrl(resume_args(dir));
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(fs::exists(run + "/checkpoints/last/manifest.json"));
}

TEST_CASE("garbled log rows are refused on resume, naming the file and line") {
  TempDir dir;
  const std::string run = interrupted_tiny_run(dir);
  const std::string progress = read_text(run + "/progress.csv");
  const size_t second_row = progress.find('\n', progress.find('\n') + 1) + 1;
  std::string garbled = progress;
  garbled.replace(second_row, 1, "5");  // the episode number of row 2
  write_text(run + "/progress.csv", garbled);
  CHECK_THAT(refused(resume_args(dir), dir.path()).err,
             Contains("progress.csv:3: episode \"5\" where episode 2 belongs"));
  garbled = progress;
  garbled.insert(garbled.find(',', second_row) + 1, "x");  // env_steps no longer a number
  write_text(run + "/progress.csv", garbled);
  CHECK_THAT(refused(resume_args(dir), dir.path()).err,
             Contains("progress.csv:3: env_steps = \"x") && Contains("is not a number"));
  garbled = progress;
  garbled.insert(second_row, "1,");  // one cell too many
  write_text(run + "/progress.csv", garbled);
  CHECK_THAT(refused(resume_args(dir), dir.path()).err, Contains("progress.csv:3: a row of"));
  write_text(run + "/progress.csv", progress);

  const std::string monitor = read_text(run + "/monitor.csv");
  write_text(run + "/monitor.csv", monitor.substr(0, monitor.size() - 3) + "zz\n");
  CHECK_THAT(refused(resume_args(dir), dir.path()).err, Contains("monitor.csv:4: t = "));
  write_text(run + "/monitor.csv", monitor);
  CHECK(run_guidedrl(resume_args(dir)).status == 0);
}

TEST_CASE("one writer per run directory: a second run on it exits 2 naming the holder") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(4).dump());
  const std::string run = dir.file("run");
  // Held inside its first checkpoint write long enough for the second to try.
  BackgroundRun first("run " + dir.file("config.json") + " --out " + run, dir.file("first.log"),
                      "GUIDEDRL_TEST_CHECKPOINT_DELAY_MS=4000");
  REQUIRE(wait_until([&] { return fs::exists(run + "/checkpoints"); }, 60));
  const std::string holder = "process " + std::to_string(first.pid());
  for (const std::string& flags : {std::string(" --resume"), std::string("")}) {
    const CommandResult second =
        run_guidedrl("run " + dir.file("config.json") + " --out " + run + flags);
    INFO(second.err);
    CHECK(second.status == 2);
    CHECK_THAT(second.err, Contains("in use by " + holder));
  }
  first.kill_now();
  // The kernel released the lock with the process: the run resumes.
  const CommandResult resumed =
      run_guidedrl("run " + dir.file("config.json") + " --out " + run + " --resume");
  INFO(resumed.err);
  CHECK(resumed.status == 0);
}

TEST_CASE("a sweep locks its directory and marks every point it prepares") {
  TempDir dir;
  const std::string sweep = dir.file("sweep");
  REQUIRE(run_guidedrl(two_seed_sweep(dir) + " --dry-run").status == 0);
  CHECK(read_text(sweep + "/runs/000/.guidedrl-output") == "run\n");
  CHECK(read_text(sweep + "/runs/001/.guidedrl-output") == "run\n");
  CHECK(fs::exists(sweep + "/.guidedrl-lock"));
}

TEST_CASE("a point killed after it wrote its result counts as that result in status.csv") {
  TempDir dir;
  const std::string sweep = dir.file("sweep");
  const std::string args = two_seed_sweep(dir) + " -j 2";
  REQUIRE(run_guidedrl(args).status == 0);
  // As the executor records a child killed right after its summary said "ok".
  write_text(sweep + "/logs/001.exit", R"({"exit_status": 137, "seconds": 1, "message": ""})");
  REQUIRE(run_guidedrl(args + " --resume").status == 0);
  CHECK(csv_column(sweep + "/status.csv", "exit_status") == std::vector<double>{0, 0});
}

TEST_CASE("the staging directories of killed writers go at the next start, nothing else") {
  TempDir dir;
  const std::string run = interrupted_tiny_run(dir);
  fs::create_directories(run + "/checkpoints/.last.partial.999999/agent");
  fs::create_directories(run + "/checkpoints/.best.partial.1");
  fs::create_directories(run + "/checkpoints/.other");
  REQUIRE(run_guidedrl(resume_args(dir)).status == 0);
  CHECK_FALSE(fs::exists(run + "/checkpoints/.last.partial.999999"));
  CHECK_FALSE(fs::exists(run + "/checkpoints/.best.partial.1"));
  CHECK(fs::exists(run + "/checkpoints/.other"));

  fs::create_directories(dir.file(".sim.partial.424242"));
  fs::create_directories(dir.file(".simulation.partial.1"));
  REQUIRE(run_guidedrl("simulate " + dir.file("config.json") + " --out " + dir.file("sim") +
                       " --no-timeseries")
              .status == 0);
  CHECK_FALSE(fs::exists(dir.file(".sim.partial.424242")));
  CHECK(fs::exists(dir.file(".simulation.partial.1")));
}
