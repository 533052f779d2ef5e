#include "envs/ground_motion/record_io.h"

#include <catch2/catch.hpp>

#include "core/error.h"
#include "test_support.h"

using namespace guidedrl;
using Catch::Matchers::Contains;
using guidedrl::testing::TempDir;
using guidedrl::testing::write_text;

namespace {

const std::string kValues =
    "   .1000000E-01  -.2000000E-01   .3000000E-01   .4000000E-01  -.5000000E-01\n"
    "   .6000000E-01\n";

std::string at2(const std::string& units, const std::string& size_line,
                const std::string& values = kValues) {
  return "PEER NGA STRONG MOTION DATABASE RECORD\nTest quake, 1/1/2000, Station, 90\n" + units +
         "\n" + size_line + "\n" + values;
}

}  // namespace

TEST_CASE("AT2 records read NPTS and DT in either header layout and convert g to m/s^2") {
  TempDir dir;
  write_text(dir.file("new.AT2"),
             at2("ACCELERATION TIME SERIES IN UNITS OF G", "NPTS=      6, DT=   .0050 SEC,"));
  write_text(dir.file("old.at2"),
             at2("ACCELERATION TIME HISTORY IN UNITS OF G", "    6    .00500    NPTS, DT"));
  for (const char* name : {"new.AT2", "old.at2"}) {
    const GroundMotionRecord r = read_at2_record(dir.file(name));
    CHECK(r.accel.size() == 6);
    CHECK(r.dt == 0.005);
    CHECK(r.accel[1] == Approx(-0.02 * 9.80665).epsilon(1e-15));
    CHECK(r.accel[5] == Approx(0.06 * 9.80665).epsilon(1e-15));
  }
  CHECK(read_at2_record(dir.file("new.AT2")).name == "new");
}

TEST_CASE("AT2 units other than g, and fixed-width values that touch") {
  TempDir dir;
  write_text(dir.file("gal.AT2"), at2("ACCELERATION TIME SERIES IN UNITS OF CM/S/S",
                                      "NPTS= 3, DT= .01 SEC", " 1.5E+01-2.5E+01 1.0E+02\n"));
  const GroundMotionRecord r = read_at2_record(dir.file("gal.AT2"));
  REQUIRE(r.accel.size() == 3);
  CHECK(r.accel[0] == Approx(0.15));
  CHECK(r.accel[1] == Approx(-0.25));
  CHECK(r.accel[2] == Approx(1.0));
}

TEST_CASE("malformed AT2 files are rejected with the path, the line and what was expected") {
  TempDir dir;
  const std::string truncated = dir.file("truncated.AT2");
  write_text(truncated, at2("ACCELERATION TIME SERIES IN UNITS OF G", "NPTS= 8, DT= .01 SEC"));
  CHECK_THROWS_WITH(read_at2_record(truncated),
                    truncated +
                        ": the header says NPTS = 8, but the file holds 6 values "
                        "(truncated file?)");

  const std::string feet = dir.file("feet.AT2");
  write_text(feet, at2("ACCELERATION TIME SERIES IN UNITS OF FT/S/S", "NPTS= 6, DT= .01 SEC"));
  CHECK_THROWS_WITH(read_at2_record(feet),
                    Contains(feet + ":3: unknown unit \"FT/S/S\"; accepted units: G, CM/S/S"));

  const std::string velocity = dir.file("velocity.AT2");
  write_text(velocity, at2("VELOCITY TIME SERIES IN UNITS OF CM/S", "NPTS= 6, DT= .01 SEC"));
  CHECK_THROWS_WITH(read_at2_record(velocity), Contains("is not an acceleration record"));

  const std::string no_size = dir.file("no_size.AT2");
  write_text(no_size, at2("ACCELERATION TIME SERIES IN UNITS OF G", "DT= .01 SEC"));
  CHECK_THROWS_WITH(read_at2_record(no_size), Contains(no_size + ":4: \"DT= .01 SEC\": expected"));

  const std::string text = dir.file("text.AT2");
  write_text(text, at2("ACCELERATION TIME SERIES IN UNITS OF G", "NPTS= 6, DT= .01 SEC",
                       " 0.1 0.2 abc\n"));
  CHECK_THROWS_WITH(read_at2_record(text), Contains(text + ":5: \"abc\" is not a number"));
  CHECK_THROWS_AS(read_at2_record(dir.file("absent.AT2")), InputError);
}

TEST_CASE("El Centro 1940 (RSN6, 180 deg) loads as 5372 samples at 0.01 s with PGA 0.2808 g") {
  GUIDEDRL_REQUIRE_SHARED(shared);
  const GroundMotionRecord r = read_at2_record(*shared + "/data/records/RSN6_IMPVALL_ELC180.AT2");
  CHECK(r.name == "RSN6_IMPVALL_ELC180");
  CHECK(r.accel.size() == 5372);
  CHECK(r.dt == 0.01);
  CHECK(r.pga() / 9.80665 == Approx(0.2808).margin(5e-5));
  CHECK(r.accel.front() == Approx(0.9984852e-3 * 9.80665).epsilon(1e-12));
  CHECK(r.accel.back() == Approx(-0.1790158e-3 * 9.80665).epsilon(1e-12));

  const GroundMotionRecord sylmar =
      read_at2_record(*shared + "/data/records/RSN1690_NORTH_SYL090.AT2");
  CHECK(sylmar.accel.size() == 1000);
  CHECK(sylmar.dt == 0.02);
}

TEST_CASE("CSV records: a time column or one column with dt, and checks of both") {
  TempDir dir;
  write_text(dir.file("two.csv"), "time_s,ground_accel_m_s2\n0,1.5\n0.02,-2\n0.04,0.25\n");
  write_text(dir.file("one.csv"), "ground_accel_m_s2\n1.5\n-2\n0.25\n");
  write_text(dir.file("uneven.csv"), "time_s,ground_accel_m_s2\n0,1\n0.02,2\n0.05,3\n");
  const GroundMotionRecord two = read_csv_record(dir.file("two.csv"), std::nullopt);
  CHECK(two.dt == Approx(0.02));
  CHECK(two.accel == std::vector<double>{1.5, -2.0, 0.25});
  const GroundMotionRecord one = read_csv_record(dir.file("one.csv"), 0.01);
  CHECK(one.dt == 0.01);
  CHECK(one.accel == two.accel);
  CHECK(read_csv_record(dir.file("two.csv"), 0.02).dt == Approx(0.02));

  CHECK_THROWS_WITH(read_csv_record(dir.file("two.csv"), 0.01),
                    Contains("the time column has period 0.02 s, but dt = 0.01 s was given"));
  CHECK_THROWS_WITH(read_csv_record(dir.file("one.csv"), std::nullopt),
                    Contains("one-column record needs its sample period"));
  CHECK_THROWS_WITH(read_csv_record(dir.file("uneven.csv"), std::nullopt),
                    Contains("non-uniform time column"));
  // One late step in the middle is named by its line, not by the first samples.
  write_text(dir.file("gap.csv"),
             "time_s,ground_accel_m_s2\n0,0\n0.02,0\n0.04,0\n0.07,0\n0.09,0\n");
  CHECK_THROWS_WITH(read_csv_record(dir.file("gap.csv"), std::nullopt),
                    Contains("gap.csv:5: non-uniform time column: step 0.03 s from the sample "
                             "before, the median step 0.02 s"));
}

TEST_CASE("the format follows the extension, and a file is read once per process") {
  CHECK(record_format_from_extension("a/b/RSN6.AT2") == RecordFormat::kAt2);
  CHECK(record_format_from_extension("x.at2") == RecordFormat::kAt2);
  CHECK(record_format_from_extension("x.CSV") == RecordFormat::kCsv);
  CHECK(!record_format_from_extension("x.txt"));

  TempDir dir;
  write_text(dir.file("r.csv"), "ground_accel_m_s2\n1\n2\n");
  const auto first = load_record(dir.file("r.csv"), RecordFormat::kCsv, 0.01);
  write_text(dir.file("r.csv"), "ground_accel_m_s2\n7\n8\n9\n");
  CHECK(load_record(dir.file("r.csv"), RecordFormat::kCsv, 0.01) == first);  // cached
  CHECK(load_record(dir.file("r.csv"), RecordFormat::kCsv, 0.02)->accel.size() == 3);
}
