#include <catch2/catch.hpp>
#include <cmath>

#include "envs/ground_motion/builtin_records.h"
#include "envs/ground_motion/ground_motion.h"
#include "envs/ground_motion/kanai_tajimi.h"
#include "test_support.h"

using namespace guidedrl;
using Catch::Matchers::Contains;
using guidedrl::testing::input_error_of;
using guidedrl::testing::TempDir;
using guidedrl::testing::write_text;

namespace {

// Builds a source from a block whose relative paths resolve against `directory`; the defaults
// used are echoed into the block.
std::unique_ptr<GroundMotionSource> source_in(Json& block, const std::string& directory = "") {
  const auto origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", directory});
  ConfigReader reader(&block, "env.ground_motion", origin);
  return make_ground_motion(reader);
}

std::unique_ptr<GroundMotionSource> source_of(Json block, const std::string& directory = "") {
  return source_in(block, directory);
}

std::string error_of(Json block, const std::string& directory = "") {
  return input_error_of([&] { source_of(std::move(block), directory); });
}

// 0.1 s of a ramp at 0.02 s: 0, 1, ..., 5.
void write_ramp(const TempDir& dir) {
  write_text(dir.file("ramp.csv"),
             "time_s,ground_accel_m_s2\n0,0\n0.02,1\n0.04,-2\n0.06,3\n0.08,4\n0.1,-5\n");
}

const Json kGenerator = {
    {"type", "kanai_tajimi"}, {"s0", 0.01}, {"dt", 0.02}, {"duration", 2.0}, {"seed", 5}};

}  // namespace

TEST_CASE("a record block scales, cuts a window and pads with zeros, without resampling") {
  TempDir dir;
  write_ramp(dir);
  const auto plain = source_of({{"path", "ramp.csv"}}, dir.path())->draw(0);
  CHECK(plain->accel == std::vector<double>{0, 1, -2, 3, 4, -5});
  CHECK(plain->name == "ramp");

  auto scaled = source_of({{"path", "ramp.csv"}, {"scale", 2.0}}, dir.path())->draw(0);
  CHECK(scaled->accel == std::vector<double>{0, 2, -4, 6, 8, -10});
  auto to_pga = source_of({{"path", "ramp.csv"}, {"target_pga", 2.5}}, dir.path())->draw(0);
  CHECK(to_pga->pga() == 2.5);
  CHECK(to_pga->accel[1] == 0.5);

  // Window [0.03, 0.09] s holds the samples at 0.04, 0.06, 0.08; time restarts at 0.
  auto window =
      source_of({{"path", "ramp.csv"}, {"window", {0.03, 0.09}}, {"target_pga", 1.0}}, dir.path())
          ->draw(0);
  CHECK(window->accel == std::vector<double>{-0.5, 0.75, 1.0});
  CHECK(window->dt == Approx(0.02));

  auto padded = source_of({{"path", "ramp.csv"}, {"pad_to_duration", 0.2}}, dir.path())->draw(0);
  CHECK(padded->accel.size() == 11);
  CHECK(padded->duration() == Approx(0.2));
  CHECK(padded->accel[5] == -5.0);
  CHECK(padded->accel[10] == 0.0);
}

TEST_CASE("bad record blocks are rejected naming the key, the value and what is accepted") {
  TempDir dir;
  write_ramp(dir);
  const Json ramp = {{"path", "ramp.csv"}};
  auto with = [&](const char* key, Json value) {
    Json block = ramp;
    block[key] = std::move(value);
    return error_of(block, dir.path());
  };
  CHECK(with("target_pga", -1.0) ==
        "test.json: env.ground_motion.target_pga = -1.0: expected a number > 0");
  CHECK_THAT(with("window", {0.05, 0.01}), Contains("expected [t_start, t_end] in seconds"));
  CHECK_THAT(with("window", {0.5, 0.9}), Contains("holds fewer than 2 samples"));
  CHECK_THAT(with("format", "wav"), Contains("expected one of auto, csv, at2"));
  CHECK_THAT(with("dt", 0.01), Contains("the time column has period 0.02 s"));
  CHECK_THAT(error_of({{"path", "ramp.csv"}, {"scale", 2}, {"target_pga", 1}}, dir.path()),
             Contains("set either scale or target_pga, not both"));
  CHECK_THAT(error_of({{"path", "absent.AT2"}}, dir.path()),
             Contains("env.ground_motion.path = \"absent.AT2\": file not found: " + dir.path() +
                      "/absent.AT2"));
  CHECK_THAT(error_of({{"path", "ramp.txt"}}, dir.path()),
             Contains("cannot tell the format from the extension"));
  CHECK_THAT(error_of({{"path", "ramp.csv"}, {"sacle", 2}}, dir.path()),
             Contains("env.ground_motion.sacle: unknown key; did you mean "
                      "\"env.ground_motion.scale\"?"));
  CHECK_THAT(error_of({{"type", "lsit"}}), Contains("did you mean \"list\"?"));
}

TEST_CASE("built-in records need no files") {
  REQUIRE(builtin_record_names() ==
          std::vector<std::string>{"paper_like_test", "paper_like_train"});
  const auto train = source_of({{"path", "builtin:paper_like_train"}})->draw(0);
  const auto test =
      source_of({{"path", "builtin:paper_like_test"}, {"interpolation", "hold"}})->draw(0);
  CHECK(train->name == "paper_like_train");
  CHECK(train->accel.size() == 1001);
  CHECK(train->dt == 0.02);
  CHECK(train->pga() == Approx(5.7).epsilon(1e-14));
  CHECK(test->pga() == Approx(5.4).epsilon(1e-14));
  CHECK(train == builtin_record("paper_like_train"));  // generated once
  // Quiet lead-in, strong phase, decay.
  auto rms = [](const GroundMotionRecord& r, double t0, double t1) {
    double sum = 0.0;
    int n = 0;
    for (size_t i = 0; i < r.accel.size(); ++i) {
      if (i * r.dt >= t0 && i * r.dt < t1) sum += r.accel[i] * r.accel[i], ++n;
    }
    return std::sqrt(sum / n);
  };
  for (const auto& r : {train, test}) {
    CHECK(rms(*r, 0.0, 2.0) < 0.15 * rms(*r, 6.0, 8.0));
    CHECK(rms(*r, 13.0, 20.0) < 0.05 * rms(*r, 6.0, 8.0));
  }
  CHECK(rms(*train, 0.0, 4.0) < rms(*test, 0.0, 4.0));  // the test record starts earlier

  CHECK_THAT(error_of({{"path", "builtin:paper_like_tset"}}),
             Contains("unknown built-in record; did you mean \"builtin:paper_like_test\"? "
                      "expected one of builtin:paper_like_test, builtin:paper_like_train"));
  CHECK_THAT(error_of({{"path", "builtin:paper_like_test"}, {"dt", 0.01}}),
             Contains("a built-in record has its own sample period"));
}

TEST_CASE("a generator draws per episode: random by the reset seed, cycle in turn, or fixed") {
  Json random = kGenerator;
  auto a = source_in(random), b = source_of(random);
  const auto first = a->draw(11);
  b->draw(3);
  b->draw(4);
  CHECK(b->draw(11)->accel == first->accel);  // the seed decides, not the history
  CHECK(a->draw(12)->accel != first->accel);
  CHECK(a->draw(11)->accel == first->accel);
  CHECK(first->seed < (uint64_t{1} << 53));
  CHECK(random["per_episode"] == "random");  // the default, echoed

  Json fixed = kGenerator;
  fixed["per_episode"] = "fixed";
  auto f = source_of(fixed);
  CHECK(f->draw(1) == f->draw(2));
  CHECK(f->draw(3)->seed == 5);
  // A realisation is regenerated from the seed it reports.
  fixed["seed"] = first->seed;
  CHECK(source_of(fixed)->draw(0)->accel == first->accel);

  Json cycle = kGenerator;
  cycle["per_episode"] = "cycle";
  auto c1 = source_of(cycle), c2 = source_of(cycle);
  const auto c_first = c1->draw(100), c_second = c1->draw(100);
  CHECK(c_first->accel != c_second->accel);
  CHECK(c2->draw(7)->accel == c_first->accel);  // the draw count decides, not the seed
  CHECK(c2->draw(8)->accel == c_second->accel);
  REQUIRE(c1->generator() != nullptr);
  CHECK(c1->generator()->options().dt == 0.02);
}

TEST_CASE("a list draws its records in turn, at random or always the first") {
  TempDir dir;
  write_ramp(dir);
  write_text(dir.file("flat.csv"), "ground_accel_m_s2\n1\n1\n1\n");
  const Json records = {{{"path", "ramp.csv"}}, {{"path", "flat.csv"}, {"dt", 0.01}}, kGenerator};
  auto names = [&](const std::string& mode, std::vector<uint64_t> seeds) {
    auto source =
        source_of({{"type", "list"}, {"per_episode", mode}, {"records", records}}, dir.path());
    std::vector<std::string> out;
    for (uint64_t seed : seeds) out.push_back(source->draw(seed)->name.substr(0, 4));
    CHECK(source->generator() == nullptr);
    return out;
  };
  using Names = std::vector<std::string>;
  CHECK(names("cycle", {9, 9, 9, 9}) == Names{"ramp", "flat", "kana", "ramp"});
  CHECK(names("fixed", {1, 2, 3}) == Names{"ramp", "ramp", "ramp"});
  std::vector<uint64_t> seeds;
  for (uint64_t s = 0; s < 60; ++s) seeds.push_back(s);
  const Names random = names("random", seeds);
  CHECK(names("random", seeds) == random);
  for (const char* name : {"ramp", "flat", "kana"}) {
    const auto n = std::count(random.begin(), random.end(), name);
    CHECK(n > 10);  // about 20 each
  }
  Json cycle = {{"type", "list"}, {"records", records}};
  source_in(cycle, dir.path());
  CHECK(cycle["per_episode"] == "cycle");  // the default, echoed

  CHECK_THAT(error_of({{"type", "list"}, {"records", Json::array()}}),
             Contains("env.ground_motion.records = []: expected a non-empty list"));
  CHECK_THAT(
      error_of({{"type", "list"},
                {"records", {{{"path", "builtin:paper_like_test"}, {"interpolation", "hold"}}}}}),
      Contains("env.ground_motion.records.0.interpolation = \"hold\": set interpolation "
               "on the list"));
  CHECK_THAT(error_of({{"type", "list"}, {"records", {{{"type", "list"}}}}}),
             Contains("env.ground_motion.records.0.type = \"list\": expected one of record, "
                      "kanai_tajimi"));
  CHECK_THAT(error_of({{"type", "list"},
                       {"records", {{{"path", "builtin:paper_like_test"}, {"scael", 2}}}}}),
             Contains("env.ground_motion.records.0.scael: unknown key"));
}
