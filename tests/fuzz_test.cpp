// Seeded mutations of a config and of ground-motion records, fed to the CLI as a hostile user
// would: every case must end 0, 2 or 3 within its time limit (never by a signal, a hang or an
// "internal error"), a refusal (2) within seconds, in one line, leaving no output directory.
#include <fmt/format.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>

#include "process_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;
namespace fs = std::filesystem;

namespace {

constexpr double kCaseSeconds = 60;     // anything slower counts as a hang
constexpr double kRefusalSeconds = 15;  // a refused input is refused before the work starts

// A config small enough that an accepted mutation trains in a second or two.
Json fuzz_base() {
  Json config = tiny_config(1);
  config["env"]["steps"] = 50;
  config["description"] = "fuzz base";
  return config;
}

// Values no config should hold, and some it may.
Json hostile_value(std::mt19937& random) {
  const std::vector<Json> values = {0,
                                    -1,
                                    1e9,
                                    1e19,
                                    -1e308,
                                    1e308,
                                    1e-300,
                                    2.5,
                                    2147483648,
                                    "x",
                                    "",
                                    nullptr,
                                    true,
                                    Json::array(),
                                    Json::object(),
                                    {1e9, 1e9},
                                    "builtin:nosuch",
                                    "/dev/zero",
                                    "${NO_SUCH_VARIABLE}"};
  return values[std::uniform_int_distribution<size_t>(0, values.size() - 1)(random)];
}

// Every path to a value inside `json` (objects and lists walked), as JSON pointers.
void leaf_paths(const Json& json, const std::string& at, std::vector<std::string>& out) {
  if (json.is_object()) {
    for (const auto& [key, value] : json.items()) leaf_paths(value, at + "/" + key, out);
  } else if (json.is_array()) {
    for (size_t i = 0; i < json.size(); ++i) leaf_paths(json[i], at + "/" + std::to_string(i), out);
  }
  out.push_back(at);
}

template <typename T>
T pick(const std::vector<T>& items, std::mt19937& random) {
  return items[std::uniform_int_distribution<size_t>(0, items.size() - 1)(random)];
}

// A mutated config: its text, and what was done to it (for the failure message).
struct Mutation {
  std::string text, what;
};

// Removes the value at `target` (a key or a list item).
void erase_at(Json& config, const Json::json_pointer& target) {
  Json& parent = config[target.parent_pointer()];
  if (parent.is_array()) {
    parent.erase(std::stoul(target.back()));
  } else {
    parent.erase(target.back());
  }
}

// One mutated config, `dir` holding any file it refers to.
Mutation mutated_config(std::mt19937& random, const TempDir& dir) {
  Json config = fuzz_base();
  std::vector<std::string> paths;
  leaf_paths(config, "", paths);
  const std::string path = pick(paths, random);
  const Json::json_pointer target(path);
  switch (std::uniform_int_distribution<int>(0, 9)(random)) {
    case 0:
    case 1:
    case 2: {
      const Json value = hostile_value(random);
      config[target] = value;
      return {config.dump(), path + " = " + value.dump()};
    }
    case 3:
      if (target.empty()) return {"{}", "an empty config"};
      erase_at(config, target);
      return {config.dump(), path + " removed"};
    case 4: {
      std::string text = config.dump(2);
      const size_t at = std::uniform_int_distribution<size_t>(0, text.size() - 1)(random);
      if (random() % 2) return {text.substr(0, at), "cut at byte " + std::to_string(at)};
      text[at] = static_cast<char>(random() % 256);
      return {text, "byte " + std::to_string(at) + " changed"};
    }
    case 5: {
      std::string text = config.dump();
      return {text.insert(text.find("\"env\":{") + 7, "\"steps\":7,"), "env.steps given twice"};
    }
    case 6: {  // under a key nothing reads
      const size_t depth = pick<size_t>({65, 1000, 100000}, random);
      std::string text = config.dump();
      text.insert(1, "\"description2\":" + std::string(depth, '[') + std::string(depth, ']') + ",");
      return {text, "lists nested " + std::to_string(depth) + " deep"};
    }
    case 7:
      config["train"][std::string(1 << 20, 'k')] = 1;
      return {config.dump(), "a key of 1 MiB"};
    case 8: {
      const std::string fifo = dir.file("fifo");
      if (!fs::exists(fifo)) ::mkfifo(fifo.c_str(), 0600);
      config["extends"] =
          pick<std::string>({"/dev/zero", fifo, dir.path(), "missing.json"}, random);
      return {config.dump(), "extends " + config["extends"].dump()};
    }
    default: {  // sizes that would mean unbounded work or memory
      const std::string size =
          pick<std::string>({"/env/dt", "/env/integrator/substeps", "/env/history",
                             "/agent/replay_capacity", "/agent/batch_size", "/agent/actor/widths/0",
                             "/agent/critic/widths", "/train/updates_per_step", "/train/episodes"},
                            random);
      const Json huge = pick<Json>({1e9, 1e12, 1e19, std::vector<int>(1000, 16)}, random);
      config[Json::json_pointer(size)] = huge;
      return {config.dump(), size + " = " + huge.dump().substr(0, 40)};
    }
  }
}

std::string at2_text(long count, const std::string& dt) {
  std::string text = "PEER NGA STRONG MOTION DATABASE RECORD\nfuzz record\n";
  text += "ACCELERATION TIME SERIES IN UNITS OF G\n";
  text += "NPTS=" + std::to_string(count) + ", DT=" + dt + " SEC\n";
  for (long i = 0; i < 200; ++i) text += fmt::format("{:.6E}\n", 0.01 * std::sin(0.1 * i));
  return text;
}

// One mutated record file in `dir`, or a path that is no record file; returns its path.
std::string mutated_record(std::mt19937& random, const TempDir& dir, int index) {
  if (random() % 8 == 0) {
    const std::string fifo = dir.file("fifo.csv");
    if (!fs::exists(fifo)) ::mkfifo(fifo.c_str(), 0600);
    return pick<std::string>({"/dev/zero", fifo, dir.path() + "/"}, random);
  }
  const bool at2 = random() % 2;
  const std::string path = dir.file("record" + std::to_string(index) + (at2 ? ".AT2" : ".csv"));
  std::string text;
  if (at2) {
    const std::string dt =
        pick<std::string>({"0.02", "1e-300", "0", "-1", "1e300", "x", "nan"}, random);
    const long count = pick<long>({200, 0, 1, 199, 201, 2147483647L}, random);
    text = at2_text(count, dt);
    if (random() % 3 == 0) text = text.replace(text.find("NPTS="), 5, "NPTS=10000000000000000000");
  } else {
    const double step = pick<double>({0.02, 1e-12, 0, -0.02, 1e9}, random);
    text = "time_s,ground_accel_m_s2\n";
    for (int i = 0; i < 200; ++i) text += fmt::format("{},{}\n", i * step, 0.1 * std::sin(0.2 * i));
  }
  switch (random() % 4) {
    case 0:
      text = text.substr(0, std::uniform_int_distribution<size_t>(0, text.size())(random));
      break;
    case 1:
      text[std::uniform_int_distribution<size_t>(0, text.size() - 1)(random)] =
          static_cast<char>(random() % 256);
      break;
    default:
      break;
  }
  write_text(path, text);
  return path;
}

// The first bytes of a regular file (what a failure message shows of a record); the path alone
// for anything else, which reading could block on or never finish.
std::string head_of(const std::string& path, size_t bytes) {
  if (!fs::is_regular_file(path)) return path;
  std::ifstream in(path, std::ios::binary);
  std::string head(bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<size_t>(in.gcount()));
  return head;
}

// Runs one case and checks its ending.
void check_case(const std::string& args, const std::string& out, const std::string& what) {
  INFO(what);
  INFO("guidedrl " << args.substr(0, 300));
  const auto start = std::chrono::steady_clock::now();
  const CommandResult r = run_guidedrl_within(kCaseSeconds, args);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO("exit " << r.status << " after " << seconds << " s: " << r.err.substr(0, 400));
  CHECK((r.status == 0 || r.status == 2 || r.status == 3));
  CHECK(r.err.find("internal error") == std::string::npos);
  if (r.status == 2) {
    CHECK(seconds < kRefusalSeconds);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.size() < 2000);
    CHECK_FALSE(fs::exists(out));
  }
}

void fuzz_configs(uint32_t seed, int cases) {
  TempDir dir;
  std::mt19937 random(seed);
  for (int i = 0; i < cases; ++i) {
    const std::string config = dir.file("config" + std::to_string(i) + ".json");
    const Mutation mutation = mutated_config(random, dir);
    write_text(config, mutation.text);
    // Alternately trained and simulated: both commands read the whole config.
    const std::string out = dir.file("out" + std::to_string(i));
    const std::string command = i % 2 ? "simulate " + config + " --no-timeseries" : "run " + config;
    check_case(command + " --out " + out, out, "config mutation: " + mutation.what);
  }
}

void fuzz_records(uint32_t seed, int cases) {
  TempDir dir;
  std::mt19937 random(seed);
  for (int i = 0; i < cases; ++i) {
    const std::string record = mutated_record(random, dir, i);
    Json config = fuzz_base();
    config["env"]["ground_motion"] = {{"type", "record"}, {"path", record}};
    const std::string config_path = dir.file("config" + std::to_string(i) + ".json");
    write_text(config_path, config.dump());
    const std::string out = dir.file("sim" + std::to_string(i));
    check_case("simulate " + config_path + " --out " + out + " --no-timeseries", out,
               "record: " + head_of(record, 200));
  }
}

}  // namespace

TEST_CASE("mutated configs end 0, 2 or 3, and refusals leave nothing (seed 1)") {
  fuzz_configs(1, 25);
}
TEST_CASE("mutated configs end 0, 2 or 3, and refusals leave nothing (seed 2)") {
  fuzz_configs(2, 25);
}
TEST_CASE("mutated configs end 0, 2 or 3, and refusals leave nothing (seed 3)") {
  fuzz_configs(3, 25);
}
TEST_CASE("mutated records end 0, 2 or 3, and refusals leave nothing (seed 1)") {
  fuzz_records(1, 25);
}
TEST_CASE("mutated records end 0, 2 or 3, and refusals leave nothing (seed 2)") {
  fuzz_records(2, 25);
}
