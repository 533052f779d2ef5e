// Hostile inputs are refused before any work, in one line: deep or repeated JSON, files that are
// not regular, sizes that mean unbounded work or memory, and user text too long to echo.
#include <sys/stat.h>
#include <torch/torch.h>  // before Catch, whose CHECK it would otherwise replace

#include <catch2/catch.hpp>
#include <filesystem>

#include "algorithms/lac/lac_agent.h"
#include "core/config.h"
#include "envs/duffing_env.h"
#include "envs/ground_motion/ground_motion.h"
#include "envs/ground_motion/record_io.h"
#include "experiments/run_options.h"
#include "policies/networks/mlp.h"
#include "test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

std::string path_block(const std::string& path) { return "{\"path\": \"" + path + "\"}"; }

// `levels` nested lists: "[[[]]]" for 3.
std::string nested_lists(size_t levels) {
  return std::string(levels, '[') + std::string(levels, ']');
}

ConfigDocument document(const std::string& text) {
  ConfigDocument doc;
  doc.root = Json::parse(text);
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", ""});
  return doc;
}

// The InputError of reading `key` of `text`'s top level with `read`, or "(accepted)".
template <class Read>
std::string error_of_block(const std::string& text, Read read) {
  ConfigDocument doc = document(text);
  ConfigReader block = doc.top();
  return input_error_of([&] { read(block); });
}

std::string env_error(const std::string& text) {
  return error_of_block(text, [](ConfigReader& block) { DuffingEnvOptions::from_config(block); });
}

std::string ground_motion_error(const std::string& text, std::optional<double> control_period) {
  return error_of_block(text,
                        [&](ConfigReader& block) { make_ground_motion(block, control_period); });
}

std::string agent_error(const std::string& text, const AgentSpec& spec = {16, 1, 0}) {
  return error_of_block(text, [&](ConfigReader& block) { LacOptions::from_config(block, spec); });
}

std::string train_error(const std::string& text) {
  return error_of_block(text, [](ConfigReader& block) { TrainOptions::from_config(block); });
}

std::string fifo_in(const TempDir& dir) {
  const std::string path = dir.file("fifo");
  REQUIRE(::mkfifo(path.c_str(), 0600) == 0);
  return path;
}

const std::string kQuickstart =
    std::string(GUIDEDRL_SOURCE_DIR) + "/experiments/configs/quickstart.json";
const std::string kShortRun =
    " --set train.episodes=1 --set env.steps=50 --set train.learning_starts=256";

}  // namespace

TEST_CASE("JSON nested 64 levels deep is read, 65 levels is refused naming the file") {
  const TempDir dir;
  write_text(dir.file("64.json"), nested_lists(64));
  CHECK(read_json_file(dir.file("64.json")).is_array());
  write_text(dir.file("65.json"), nested_lists(65));
  CHECK_THROWS_WITH(read_json_file(dir.file("65.json")),
                    StartsWith(dir.file("65.json") + ": 0.0.0.") &&
                        Contains(": JSON nested more than 64 levels deep"));

  // Anywhere in a config, even under a key nothing reads, and in a base it extends.
  write_text(dir.file("deep.json"), "{\"description\": " + nested_lists(100000) + "}");
  CHECK_THROWS_WITH(load_config(dir.file("deep.json")),
                    StartsWith(dir.file("deep.json") + ": description.0.0.") &&
                        Contains("JSON nested more than 64 levels deep"));
  write_text(dir.file("child.json"), R"({"extends": "deep.json"})");
  CHECK_THROWS_WITH(load_config(dir.file("child.json")),
                    StartsWith(dir.file("deep.json") + ": description"));
  write_text(dir.file("ok.json"), "{\"description\": " + nested_lists(63) + "}");
  CHECK(load_config(dir.file("ok.json")).root.contains("description"));
}

TEST_CASE("a --set value or path nested too deep is refused naming the flag") {
  Json root = Json::object();
  const std::string deep = nested_lists(100000);
  CHECK_THROWS_WITH(apply_override(root, "x=" + deep),
                    StartsWith("--set x=[[[[") && Contains("JSON nested more than 64 levels deep"));
  CHECK_THROWS_WITH(apply_override(root, "x=" + deep, "--sweep"), StartsWith("--sweep x=[[["));
  apply_override(root, "x=" + nested_lists(64));
  CHECK(root["x"].is_array());
  CHECK_THROWS_WITH(parse_value(deep), StartsWith("command-line value: 0.0."));

  std::string path = "a";
  for (int i = 1; i < 64; ++i) path += ".a";
  apply_override(root, path + "=1");
  CHECK_THROWS_WITH(apply_override(root, path + ".a=1"),
                    Contains("is 65 levels deep; expected at most 64"));
}

TEST_CASE("a duplicate key is refused naming its JSON path") {
  const TempDir dir;
  write_text(dir.file("cfg.json"), R"({"agent": {"lr_actor": 1e-3, "lr_actor": 2e-3}})");
  CHECK(input_error_of([&] { load_config(dir.file("cfg.json")); }) ==
        dir.file("cfg.json") + ": agent.lr_actor: duplicate key");
  write_text(
      dir.file("list.json"),
      R"({"test": {"records": [{"path": "a"}, [1, {"x": 1}], {"path": "b", "path": "c"}]}})");
  CHECK(input_error_of([&] { read_json_file(dir.file("list.json")); }) ==
        dir.file("list.json") + ": test.records.2.path: duplicate key");
  // The same key in different objects is no duplicate.
  write_text(dir.file("fine.json"), R"({"a": {"x": 1}, "b": {"x": 1}, "x": [{"x": 1}, {"x": 2}]})");
  CHECK(read_json_file(dir.file("fine.json")).size() == 3);
  Json root = Json::object();
  CHECK(input_error_of([&] { apply_override(root, R"(agent={"a": 1, "a": 2})"); }) ==
        R"(--set agent={"a": 1, "a": 2}: a: duplicate key)");
}

TEST_CASE("only regular files of a bounded size are read as configs and extends bases") {
  const TempDir dir;
  const std::string fifo = fifo_in(dir);
  const std::string refusal =
      "not a regular file (a device, a FIFO or a socket); expected a "
      "regular file of at most 16 MiB";
  CHECK(input_error_of([] { load_config("/dev/zero"); }) == "/dev/zero: " + refusal);
  CHECK(input_error_of([&] { load_config(fifo); }) == fifo + ": " + refusal);
  CHECK_THAT(input_error_of([&] { read_json_file(fifo); }),
             StartsWith(fifo + ": not a regular file") && Contains("at most 256 MiB"));
  CHECK(input_error_of([&] { load_config(dir.path()); }) ==
        dir.path() + ": a directory; expected a regular file of at most 16 MiB");

  write_text(dir.file("zero.json"), R"({"extends": "/dev/zero"})");
  CHECK(input_error_of([&] { load_config(dir.file("zero.json")); }) ==
        dir.file("zero.json") + ": extends = \"/dev/zero\": /dev/zero: " + refusal);
  write_text(dir.file("fifo.json"), R"({"extends": "fifo"})");
  CHECK_THROWS_WITH(load_config(dir.file("fifo.json")),
                    StartsWith(dir.file("fifo.json") + ": extends = \"fifo\": "));

  write_text(dir.file("big.json"), "{}");
  std::filesystem::resize_file(dir.file("big.json"), kMaxConfigBytes);
  CHECK(input_error_of([&] { load_config(dir.file("big.json")); }).find("MiB") ==
        std::string::npos);
  std::filesystem::resize_file(dir.file("big.json"), kMaxConfigBytes + 1);
  CHECK(input_error_of([&] { load_config(dir.file("big.json")); }) ==
        dir.file("big.json") + ": 16.0 MiB; expected a regular file of at most 16 MiB");
}

TEST_CASE("only regular files of a bounded size are read as ground-motion records") {
  const TempDir dir;
  const std::string fifo = fifo_in(dir);
  CHECK_THROWS_WITH(read_csv_record(fifo, 0.01),
                    fifo +
                        ": not a regular file (a device, a FIFO or a socket); expected a "
                        "regular file of at most 256 MiB");
  CHECK_THROWS_WITH(read_at2_record("/dev/zero"), StartsWith("/dev/zero: not a regular file"));
  CHECK(ground_motion_error(R"({"path": "/dev/zero", "format": "csv", "dt": 0.01})", 0.02) ==
        "test.json: path = \"/dev/zero\": not a regular file (a device, a FIFO or a socket); "
        "expected a regular file of at most 256 MiB");
  CHECK_THAT(ground_motion_error("{\"path\": \"" + fifo + "\", \"format\": \"at2\"}", 0.02),
             Contains("path = \"" + fifo + "\": not a regular file"));

  write_text(dir.file("big.csv"), "0\n");
  std::filesystem::resize_file(dir.file("big.csv"), kMaxRecordFileBytes + 1);
  CHECK_THROWS_WITH(
      read_csv_record(dir.file("big.csv"), 0.01),
      dir.file("big.csv") + ": 256.0 MiB; expected a regular file of at most 256 MiB");
}

TEST_CASE(
    "an AT2 header's NPTS is bounded, and a record far finer than the control period is "
    "refused") {
  const TempDir dir;
  // Records are read once per process and path: each header gets its own file.
  int files = 0;
  const auto at2 = [&](const std::string& size_line) {
    const std::string path = dir.file(std::to_string(++files) + ".AT2");
    write_text(
        path, "PEER\nrecord\nACCELERATION TIME SERIES IN UNITS OF G\n" + size_line + "\n0.1 0.2\n");
    return path;
  };
  CHECK_THROWS_WITH(read_at2_record(at2("NPTS= 100000000, DT= .01 SEC")),
                    Contains("the header says NPTS = 100000000, but the file holds 2 values"));
  CHECK_THROWS_WITH(read_at2_record(at2("NPTS= 100000001, DT= .01 SEC")),
                    Contains(":4: \"NPTS= 100000001, DT= .01 SEC\": NPTS is more than 1e+08"));
  CHECK_THROWS_WITH(read_at2_record(at2("NPTS= 10000000000000000000, DT= .01 SEC")),
                    Contains("NPTS is more than 1e+08 samples"));

  // 2^-10 s samples: exactly 1e4 per 9.765625 s control period is accepted, 10002 are not.
  const std::string record = at2("NPTS= 2, DT= 0.0009765625 SEC");
  const std::string block = path_block(record);
  CHECK(ground_motion_error(block, 9.765625) == "(accepted)");
  CHECK_THAT(ground_motion_error(block, 9.767578125),
             Contains("path = \"" + record +
                      "\": sampled every 0.000976562 s: more than "
                      "10000 samples per control period of 9.76758 s"));
  CHECK_THAT(ground_motion_error(path_block(at2("NPTS= 2, DT= 1e-300 SEC")), 0.02),
             Contains("sampled every 1e-300 s"));
  const std::string generator =
      R"({"type": "kanai_tajimi", "s0": 0.01, "dt": 0.0009765625, "duration": 1})";
  CHECK(ground_motion_error(generator, 9.765625) == "(accepted)");
  CHECK_THAT(ground_motion_error(generator, 9.767578125),
             StartsWith("test.json: dt = 0.0009765625: sampled every"));

  // A one-column CSV's period is its dt key; a two-column one's is its time column.
  write_text(dir.file("fine.csv"), "time_s,ground_accel_m_s2\n0,0\n1e-12,1\n2e-12,0\n");
  CHECK_THAT(ground_motion_error(path_block(dir.file("fine.csv")), 0.02),
             Contains("sampled every 1e-12 s"));
  write_text(dir.file("one.csv"), "0\n1\n0\n");
  CHECK_THAT(ground_motion_error("{\"path\": \"" + dir.file("one.csv") + "\", \"dt\": 1e-9}", 0.02),
             StartsWith("test.json: dt = 1e-09: sampled every"));
}

TEST_CASE("padding a record is bounded by the samples it would hold") {
  CHECK_THAT(
      ground_motion_error(R"({"path": "builtin:paper_like_test", "pad_to_duration": 1e7})", 0.02),
      StartsWith("test.json: pad_to_duration = 10000000.0: 10000000 s at the record's dt = ") &&
          Contains("s would be more than 1e+08 samples"));
  CHECK(
      ground_motion_error(R"({"path": "builtin:paper_like_test", "window": [1e300, 2e300]})", 0.02)
          .find("window = [1e+300,2e+300]: holds fewer than 2 samples") != std::string::npos);
}

TEST_CASE("the env bounds its control period, substeps and integration steps per episode") {
  CHECK(env_error(R"({"dt": 1000, "steps": 1})") == "(accepted)");
  CHECK(env_error(R"({"dt": 1000.5})") == "test.json: dt = 1000.5: expected a number in (0, 1000]");
  CHECK(env_error(R"({"integrator": {"substeps": 10000}})") == "(accepted)");
  CHECK(env_error(R"({"integrator": {"substeps": 10001}})") ==
        "test.json: integrator.substeps = 10001: expected an integer (in [1, 10000])");
  CHECK(env_error(R"({"integrator": {"substeps": 1e9}})")
            .find("expected an integer (in [1, 10000])") != std::string::npos);
  CHECK(env_error(R"({"steps": 10000000, "integrator": {"substeps": 100}})") == "(accepted)");
  CHECK(env_error(R"({"steps": 10000000, "integrator": {"substeps": 101}})") ==
        "test.json: integrator.substeps = 101: steps = 10000000 control steps of 101 substeps are "
        "more than 1e+09 RK4 steps per episode");
  CHECK(env_error(R"({"history": 1000})") == "(accepted)");
  CHECK(env_error(R"({"history": 1001})") ==
        "test.json: history = 1001: expected an integer (in [1, 1000])");
}

TEST_CASE(
    "agent sizes are bounded: batch, replay capacity and its memory, network widths and "
    "depth") {
  CHECK(agent_error(R"({"batch_size": 65536})") == "(accepted)");
  CHECK(agent_error(R"({"batch_size": 65537})") ==
        "test.json: batch_size = 65537: expected an integer (in [1, 65536])");
  CHECK(agent_error(R"({"replay_capacity": 100000000})") == "(accepted)");
  CHECK(agent_error(R"({"replay_capacity": 100000001})") ==
        "test.json: replay_capacity = 100000001: expected an integer (in [1, 100000000])");
  // 4 * (2 * 4000 + 1 + 3) + 8 = 32024 bytes per transition: 536468 fit in 16 GiB.
  const AgentSpec wide{4000, 1, 0};
  CHECK(agent_error(R"({"replay_capacity": 536468})", wide) == "(accepted)");
  CHECK(agent_error(R"({"replay_capacity": 536469})", wide) ==
        "test.json: replay_capacity = 536469: 536469 transitions of 32024 bytes need 16.0 GiB; "
        "expected at most 16 GiB");

  CHECK(agent_error(R"({"critic": {"widths": [4096]}})") == "(accepted)");
  CHECK(agent_error(R"({"actor": {"widths": [4097]}})") ==
        "test.json: actor.widths = [4097]: expected a list of numbers, each in [1, 4096]");
  Json widths = Json::array();
  for (int i = 0; i < 16; ++i) widths.push_back(8);
  CHECK(agent_error("{\"critic\": {\"widths\": " + widths.dump() + "}}") == "(accepted)");
  widths.push_back(8);
  CHECK_THAT(
      agent_error("{\"critic\": {\"widths\": " + widths.dump() + "}}"),
      Contains("critic.widths = [8,8,") && Contains(": 17 hidden layers; expected at most 16"));
}

TEST_CASE("training and evaluation counts are bounded") {
  CHECK(train_error(R"({"episodes": 1000000, "updates_per_step": 1000})") == "(accepted)");
  CHECK(train_error(R"({"episodes": 1000001})") ==
        "test.json: episodes = 1000001: expected an integer (in [1, 1000000])");
  CHECK(train_error(R"({"updates_per_step": 1001})") ==
        "test.json: updates_per_step = 1001: expected an integer (in [0, 1000])");
  const auto eval_error = [](const std::string& text) {
    return error_of_block(text, [](ConfigReader& block) {
      EvalOptions::from_config(block, Json{{"path", "builtin:paper_like_train"}});
    });
  };
  CHECK(eval_error(R"({"every": 1000000})") == "(accepted)");
  CHECK(eval_error(R"({"every": 1000001})") ==
        "test.json: every = 1000001: expected an integer (in [1, 1000000])");
}

TEST_CASE("a long key is quoted in part, and found unknown quickly") {
  const std::string key(10'000'000, 'k');
  ConfigDocument doc = document("{\"env\": {\"mass\": 1, \"" + key + "\": 1}}");
  ConfigReader env = doc.reader("env");
  env.number("mass");
  const std::string message = input_error_of([&] { env.done(); });
  CHECK_THAT(message, StartsWith("test.json: env.kkkk") && Contains("...: unknown key"));
  CHECK(message.size() < 200);

  ConfigDocument flagged = document(R"({"env": {"mass": 1}})");
  apply_overrides(flagged, {"env." + key + "=1"});
  ConfigReader flagged_env = flagged.reader("env");
  flagged_env.number("mass");
  const std::string flag_message = input_error_of([&] { flagged_env.done(); });
  CHECK_THAT(flag_message, StartsWith("--set env.kkkk"));
  CHECK(flag_message.size() < 250);
  CHECK(flagged.origin->overrides.front().second.size() == std::string("--set ").size() + 80);

  Json root = Json::parse(R"({"a": 1})");
  CHECK(input_error_of([&] { apply_override(root, "a." + key + "=1"); }).size() < 200);
  CHECK(input_error_of([&] { expand_environment("${" + key + "}", "here"); }).size() < 500);
  CHECK(excerpt("abcdef", 5) == "ab...");
  CHECK(excerpt("abcde", 5) == "abcde");
}

TEST_CASE("the CLI refuses hostile inputs with exit 2 and one line, before any output") {
  const TempDir dir;
  const auto refused = [&](const std::string& command, const std::string& flags,
                           const std::string& expected) {
    const CommandResult r =
        run_guidedrl(command + " " + kQuickstart + " --out " + dir.file("out") + kShortRun + flags);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, StartsWith("guidedrl: error: ") && Contains(expected));
    CHECK(line_count(r.err) == 1);
    CHECK_FALSE(std::filesystem::exists(dir.file("out")));
  };
  // 60000 levels: within the 128 KiB a single argument may have.
  write_text(dir.file("deep.txt"), nested_lists(60000));
  refused("run", " --set \"x=$(cat " + dir.file("deep.txt") + ")\"",
          "JSON nested more than 64 levels deep");
  refused("run", " --set test.records.0.path=5", "test.records.0.path = 5: expected a string");
  refused("simulate", " --set test.records.0.path=5", "test.records.0.path = 5: expected a string");
  refused("simulate", " --set test.records.0.path=builtin:nope", "unknown built-in record");
  refused("run", " --set env.integrator.substeps=1e9", "env.integrator.substeps");
  refused("simulate", " --set env.dt=1e9", "env.dt = 1000000000.0");
  write_text(
      dir.file("tiny.AT2"),
      "PEER\nrecord\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS= 2, DT= 1e-300 SEC\n0 1\n");
  refused("run", " --set env.ground_motion.path=" + dir.file("tiny.AT2"), "sampled every 1e-300 s");
  write_text(dir.file("huge.AT2"),
             "PEER\nrecord\nACCELERATION TIME SERIES IN UNITS OF G\n"
             "NPTS= 10000000000000000000, DT= .01 SEC\n0 1\n");
  refused("simulate", " --set env.ground_motion.path=" + dir.file("huge.AT2"),
          "NPTS is more than 1e+08 samples");
  refused("run", " --set env.ground_motion.path=/dev/zero --set env.ground_motion.format=csv",
          "env.ground_motion.path = \"/dev/zero\": not a regular file");
}
