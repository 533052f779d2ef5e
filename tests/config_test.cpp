#include "core/config.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "test_support.h"

using namespace guidedrl;
using guidedrl::testing::input_error_of;

namespace {

ConfigDocument document(const std::string& text) {
  ConfigDocument doc;
  doc.root = Json::parse(text);
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", "/configs"});
  return doc;
}

}  // namespace

TEST_CASE("config reader fills defaults and echoes them into the document") {
  auto doc = document(R"({"env": {"mass": 2.0}})");
  auto env = doc.reader("env");
  CHECK(env.number("mass", 1.0, Range::positive()) == 2.0);
  CHECK(env.number("damping", 0.4) == 0.4);
  env.done();
  CHECK(doc.root["env"]["damping"] == 0.4);
}

TEST_CASE("config errors name the file, the path, the value and what is accepted") {
  auto doc = document(R"({"env": {"mass": -1, "dampng": 0.4, "steps": 2.5, "kind": "x"}})");
  auto env = doc.reader("env");
  const std::string range = input_error_of([&] { env.number("mass", 1.0, Range::positive()); });
  CHECK(range == "test.json: env.mass = -1: expected a number > 0");
  const std::string integer = input_error_of([&] { env.integer("steps", 10, Range::at_least(1)); });
  CHECK(integer.find("env.steps = 2.5: expected an integer") != std::string::npos);
  const std::string choice = input_error_of([&] { env.string("kind", "a", {"linear", "hold"}); });
  CHECK(choice.find("expected one of linear, hold") != std::string::npos);
  env.accept("mass");
  env.accept("kind");
  env.number("damping", 0.0);
  const std::string unknown = input_error_of([&] { env.done(); });
  CHECK(unknown.find("env.dampng: unknown key; did you mean \"env.damping\"?") !=
        std::string::npos);
}

TEST_CASE("number messages state the range in each reader's wording") {
  auto doc = document(R"({"env": {"x": "a", "p": 2, "n": 0, "w": [1]}})");
  auto env = doc.reader("env");
  CHECK(input_error_of([&] { env.number("x"); }) ==
        "test.json: env.x = \"a\": expected a finite number");
  CHECK(input_error_of([&] { env.number("p", 0.5, Range::closed(0, 1)); }) ==
        "test.json: env.p = 2: expected a number in [0, 1]");
  CHECK(input_error_of([&] { env.integer("n", 1, Range::at_least(1)); }) ==
        "test.json: env.n = 0: expected an integer (>= 1)");
  CHECK(input_error_of([&] { env.numbers("w", std::nullopt, 2, Range::positive()); }) ==
        "test.json: env.w = [1]: expected a list of 2 numbers, each > 0");
}

TEST_CASE("overrides set nested values as JSON, bare words as strings") {
  Json root = Json::parse(R"({"agent": {"type": "lac", "widths": [1, 2]}})");
  apply_override(root, "agent.type=sac");
  apply_override(root, "agent.lr=0.001");
  apply_override(root, "agent.widths.1=7");
  apply_override(root, "env.cost_weights=[1,2,3]");
  CHECK(root["agent"]["type"] == "sac");
  CHECK(root["agent"]["lr"] == 0.001);
  CHECK(root["agent"]["widths"][1] == 7);
  CHECK(root["env"]["cost_weights"].size() == 3);
  CHECK_THROWS_AS(apply_override(root, "noequals"), InputError);
  CHECK_THROWS_AS(apply_override(root, "agent.widths.5=1"), InputError);
}

TEST_CASE("a bad value set by --set is reported against the flag, others against the file") {
  ConfigDocument doc = document(R"({"env": {"mass": 1.0, "dt": 0.02}})");
  apply_overrides(doc, {"env.stifness=100", "agent={\"batch_size\": -3}"});
  CHECK(doc.root["env"]["stifness"] == 100);
  ConfigReader env = doc.reader("env");
  CHECK(input_error_of([&] { env.number("mass", std::nullopt, Range::at_least(2.0)); }) ==
        "test.json: env.mass = 1.0: expected a number >= 2");
  env.number("dt", 0.01);
  CHECK(input_error_of([&] {
          env.done();
        }).rfind("--set env.stifness=100: env.stifness: unknown key", 0) == 0);
  ConfigReader agent = doc.reader("agent");  // set as a whole object: its keys name the flag too
  CHECK(input_error_of([&] {
          agent.integer("batch_size", 256, Range::at_least(1));
        }).rfind("--set agent={\"batch_size\": -3}: agent.batch_size = -3: expected", 0) == 0);
}

TEST_CASE("paths are relative to the config file and expand environment variables") {
  ::setenv("GUIDEDRL_TEST_DIR", "/data", 1);
  ::unsetenv("GUIDEDRL_TEST_UNSET");
  auto doc = document(R"({"a": "rec.csv", "b": "${GUIDEDRL_TEST_DIR}/r.csv",
                          "c": "${GUIDEDRL_TEST_UNSET}/r.csv", "d": "builtin:x"})");
  auto top = doc.top();
  CHECK(top.path_value("a") == "/configs/rec.csv");
  CHECK(top.path_value("b") == "/data/r.csv");
  CHECK(top.path_value("d") == "builtin:x");
  const std::string unset = input_error_of([&] { top.path_value("c"); });
  CHECK(unset.find("GUIDEDRL_TEST_UNSET") != std::string::npos);
}

TEST_CASE("extends merges the extending config over its base, relative to the extending file") {
  const guidedrl::testing::TempDir scratch;
  const std::string& dir = scratch.path();
  std::filesystem::create_directories(dir + "/sub");
  std::ofstream(dir + "/base.json") << R"({"a": {"x": 1, "y": 2}, "list": [1, 2], "gone": 3})";
  std::ofstream(dir + "/sub/child.json")
      << R"({"extends": "../base.json", "a": {"y": 5}, "list": [7], "gone": null})";
  const ConfigDocument doc = load_config(dir + "/sub/child.json");
  CHECK(doc.root == Json::parse(R"({"a": {"x": 1, "y": 5}, "list": [7]})"));

  std::ofstream(dir + "/missing.json") << R"({"extends": "nowhere.json"})";
  const std::string missing = input_error_of([&] { load_config(dir + "/missing.json"); });
  CHECK(missing.find(dir + "/missing.json: extends = \"nowhere.json\"") != std::string::npos);
  CHECK(missing.find("cannot open " + dir + "/nowhere.json") != std::string::npos);

  std::ofstream(dir + "/loop.json") << R"({"extends": "loop.json"})";
  CHECK(input_error_of([&] { load_config(dir + "/loop.json"); }).find("a cycle?") !=
        std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("a section that only a --set created is reported against the flag") {
  ConfigDocument doc = document(R"({"train": {"episodes": 3}})");
  apply_overrides(doc, {"trian.episodes=2"});
  CHECK(input_error_of([&] {
          ConfigReader top = doc.top();
          top.accept("train");
          top.done();
        }).rfind("--set trian.episodes=2: trian: unknown key", 0) == 0);
}

TEST_CASE("counts beyond int and seeds beyond 2^53 are refused, not wrapped") {
  ConfigDocument doc = document(R"({"train": {"episodes": 3000000000, "seed": 1e30}})");
  ConfigReader train = doc.reader("train");
  CHECK(input_error_of([&] { train.integer("episodes", 100, Range::at_least(1)); }) ==
        "test.json: train.episodes = 3000000000: expected an integer (>= 1), at most 2147483647");
  CHECK(input_error_of([&] {
          train.integer("seed", 0, Range::exact_non_negative());
        }).find("in [0, ") != std::string::npos);
}
