// The sweep block: axis kinds, the Cartesian product, zip groups, --sweep axes, random draws and
// path-aware errors.
#include "experiments/sweep/sweep_spec.h"

#include <catch2/catch.hpp>

#include "test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

SweepSpec spec_of(const Json& config, const std::vector<std::string>& cli = {}) {
  ConfigDocument doc;
  doc.root = config;
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"sweep.json", "."});
  return read_sweep(doc, cli);
}

std::string error_of(const Json& config, const std::vector<std::string>& cli = {}) {
  return input_error_of([&] { spec_of(config, cli); });
}

}  // namespace

TEST_CASE("axes multiply, the last varies fastest, and seed is not a group") {
  const SweepSpec spec = spec_of(
      {{"agent", {{"type", "lac"}}},
       {"sweep",
        {{"axes", {{"prior.alpha", {0.25, 0.5, 1.0}}, {"seed", {{"range", {0, 2, 1}}}}}}}}});
  CHECK(spec.command == "run");
  REQUIRE(spec.size() == 6);
  CHECK(spec.group_by == std::vector<std::string>{"prior.alpha"});
  const auto p = spec.point(3);  // alpha index 1, seed index 1
  REQUIRE(p.size() == 2);
  CHECK(p[0].path == "prior.alpha");
  CHECK(p[0].value == 0.5);
  CHECK(p[1].path == "seed");
  CHECK(p[1].value.is_number_integer());
  CHECK(p[1].value == 1);
}

TEST_CASE("range excludes stop, linspace includes both ends") {
  const SweepSpec spec = spec_of(
      {{"sweep",
        {{"axes", {{"a", {{"range", {0.0, 1.0, 0.25}}}}, {"b", {{"linspace", {1.0, 2.0, 5}}}}}}}}});
  CHECK(spec.command == "simulate");
  REQUIRE(spec.axes.size() == 2);
  REQUIRE(spec.axes[0].points.size() == 4);
  CHECK(spec.axes[0].points[3][0].get<double>() == Approx(0.75));
  REQUIRE(spec.axes[1].points.size() == 5);
  CHECK(spec.axes[1].points[1][0].get<double>() == Approx(1.25));
  CHECK(spec.axes[1].points[4][0] == 2);
}

TEST_CASE("a zip group varies its paths together, and --sweep adds an axis") {
  const SweepSpec spec =
      spec_of({{"sweep",
                {{"axes", {{"seed", {0, 1}}}},
                 {"zip", {{"prior.type", {"lqr", "zero"}}, {"agent.action_scale", {1.0, 2.0}}}}}}},
              {"agent.type=lac,sac"});
  REQUIRE(spec.size() == 2 * 2 * 2);
  const auto p = spec.point(3);  // seed 0, zip member 1, agent sac
  REQUIRE(p.size() == 4);
  CHECK(p[0].value == 0);
  CHECK(p[1].path == "agent.action_scale");
  CHECK(p[1].value == 2.0);
  CHECK(p[2].value == "zero");
  CHECK(p[3].value == "sac");
}

TEST_CASE("random axes draw reproducibly within their distributions") {
  const Json sweep = {{"sweep",
                       {{"axes",
                         {{"prior.assumed_model",
                           {{"random",
                             {{"mass", {"uniform", 0.5, 2.0}},
                              {"stiffness", {"loguniform", 50.0, 500.0}},
                              {"damping", {"normal", 0.0, 1.0}}}},
                            {"count", 400},
                            {"seed", 7}}}}}}}};
  const SweepSpec a = spec_of(sweep), b = spec_of(sweep);
  Json other = sweep;
  other["sweep"]["axes"]["prior.assumed_model"]["seed"] = 8;
  const SweepSpec c = spec_of(other);
  REQUIRE(a.size() == 400);
  CHECK(a.to_json() == b.to_json());
  CHECK(a.to_json() != c.to_json());
  const auto paths = a.paths();
  REQUIRE(paths.size() == 3);
  CHECK(paths[1] == "prior.assumed_model.mass");
  double damping_mean = 0, below_158 = 0;
  for (const auto& point : a.axes[0].points) {
    const double damping = point[0], mass = point[1], stiffness = point[2];
    CHECK(mass >= 0.5);
    CHECK(mass < 2.0);
    CHECK(stiffness >= 50.0);
    CHECK(stiffness < 500.0);
    damping_mean += damping / 400;
    below_158 += stiffness < 158.11 ? 1 : 0;  // the geometric midpoint
  }
  CHECK(std::abs(damping_mean) < 0.2);  // 4 standard errors
  CHECK(below_158 / 400 == Approx(0.5).margin(0.1));
}

TEST_CASE("bad sweep blocks name the JSON path and what is accepted") {
  CHECK_THAT(
      error_of({{"sweep", {{"axes", {{"prior.alpha", 0.5}}}}}}),
      Catch::Contains("sweep.json: sweep.axes.prior.alpha = 0.5: expected a list of values"));
  CHECK_THAT(error_of({{"sweep", {{"axes", {{"a", {{"range", {0, 1, -1}}}}}}}}}),
             Catch::Contains("sweep.axes.a") && Catch::Contains("step must be non-zero"));
  CHECK_THAT(
      error_of(
          {{"sweep", {{"axes", {{"a", {{"random", {{"m", {"gauss", 0, 1}}}}, {"count", 3}}}}}}}}),
      Catch::Contains("sweep.axes.a.random.m") && Catch::Contains("uniform"));
  CHECK_THAT(error_of({{"sweep", {{"zip", {{"a", {1, 2}}, {"b", {1}}}}}}}),
             Catch::Contains("sweep.zip.b") && Catch::Contains("equal lengths"));
  CHECK_THAT(error_of({{"sweep", {{"axis", {{"a", {1}}}}}}}),
             Catch::Contains("sweep.axis: unknown key"));
  CHECK_THAT(error_of({{"sweep", Json::object()}}), Catch::Contains("at least one axis"));
  CHECK_THAT(error_of({{"sweep", Json::object()}}, {"seed"}), Catch::Contains("--sweep seed"));
}
