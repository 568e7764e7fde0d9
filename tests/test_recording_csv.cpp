#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstring>

#include "lib/error.h"
#include "lib/io/recording_csv.h"
#include "lib/random.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

// The number codec's tests write values of any magnitude (24 decades): no plausibility check.
CsvReadOptions any_magnitude() {
  CsvReadOptions o;
  o.refuse_implausible = false;
  return o;
}

using testing::TempDir;
using testing::write_text;

// Runs f, expects an InputError, and returns its message.
using testing::error_of;

RateGroup random_group(std::size_t rows, double rate, std::uint64_t seed) {
  Rng rng(seed);
  RateGroup g(rate, 0.0);
  for (const char* name : {"position", "load", "temp_nut"}) {
    Channel c{name,
              name == std::string("position") ? "m" : (name == std::string("load") ? "N" : "K"),
              {}};
    // 24 decades of magnitude, both signs; a temperature (K) only positive, as the reader checks.
    const bool positive = name == std::string("temp_nut");
    for (std::size_t k = 0; k < rows; ++k) {
      const double v = rng.normal() * std::pow(10.0, rng.uniform(-12, 12));
      c.samples.push_back(positive ? std::abs(v) : v);
    }
    g.add(std::move(c));
  }
  return g;
}

TEST(RecordingCsv, RoundTripIsBitExact) {
  TempDir dir("roundtrip");
  const RateGroup g = random_group(5000, 3000.0, 7);
  Metadata m;
  m.set("scenario", "sine-spring-low-ball_jam");
  m.set("fault_onset_s", "90");
  write_rate_group_csv(dir.file("a.csv"), g, m);
  Metadata back_meta;
  const RateGroup back =
      read_rate_group_csv(dir.file("a.csv"), &back_meta, nullptr, any_magnitude());
  EXPECT_EQ(back.sample_rate_hz(), 3000.0);
  EXPECT_EQ(back.start_time_s(), 0.0);
  EXPECT_EQ(back.channel("load").sample_rate_hz, 3000.0);  // every channel carries its rate
  EXPECT_EQ(back.channel("load").start_time_s, 0.0);
  ASSERT_EQ(back.channels().size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(back.channels()[c].name, g.channels()[c].name);
    EXPECT_EQ(back.channels()[c].unit, g.channels()[c].unit);
    ASSERT_EQ(back.channels()[c].samples.size(), 5000u);
    EXPECT_EQ(0, std::memcmp(back.channels()[c].samples.data(), g.channels()[c].samples.data(),
                             5000 * sizeof(double)));
  }
  EXPECT_EQ(back_meta.entries(), m.entries());
  // And a second write of what was read gives the same bytes.
  write_rate_group_csv(dir.file("b.csv"), back, back_meta);
  EXPECT_EQ(testing::read_text(dir.file("a.csv")), testing::read_text(dir.file("b.csv")));
}

TEST(RecordingCsv, UnitSuffixesConvertToSi) {
  TempDir dir("units");
  write_text(dir.file("u.csv"),
             "# note: paper units\ntime_s,position_in,load_lbf,temp_nut_F,velocity_rpm,accel_z_g\n"
             "0,1,1,32,60,1\n0.001,2,1000,212,-60,-0.5\n");
  std::vector<std::string> notices;
  const RateGroup g = read_rate_group_csv(dir.file("u.csv"), nullptr, &notices);
  EXPECT_EQ(g.sample_rate_hz(), 1000.0);
  EXPECT_EQ(g.channel("position").samples[1], 0.0508);
  EXPECT_EQ(g.channel("position").unit, "m");
  EXPECT_EQ(g.channel("load").samples[0], 4.4482216152605);
  EXPECT_EQ(g.channel("temp_nut").samples[0], 273.15);
  EXPECT_DOUBLE_EQ(g.channel("temp_nut").samples[1], 373.15);
  EXPECT_DOUBLE_EQ(g.channel("velocity").samples[1], -2.0 * M_PI);
  EXPECT_EQ(g.channel("accel_z").samples[1], -0.5 * 9.80665);
  EXPECT_TRUE(notices.empty());
}

TEST(RecordingCsv, StreamingReadEqualsWholeRead) {
  TempDir dir("stream");
  const RateGroup g = random_group(1001, 24000.0, 3);
  write_rate_group_csv(dir.file("s.csv"), g, Metadata());
  RecordingCsvReader reader(dir.file("s.csv"), any_magnitude());
  EXPECT_EQ(reader.sample_rate_hz(), 24000.0);
  CsvChunk chunk;
  std::vector<double> load;
  std::size_t chunks = 0;
  while (reader.read(7, chunk) > 0) {
    load.insert(load.end(), chunk.columns[1].begin(), chunk.columns[1].end());
    ++chunks;
  }
  EXPECT_EQ(chunks, 143u);  // ceil(1001 / 7)
  EXPECT_EQ(load, g.channel("load").samples);
}

TEST(RecordingCsv, UnknownColumnIsIgnoredWithOneNotice) {
  TempDir dir("unknown");
  write_text(dir.file("x.csv"), "time_s,position_m,pressure_V,comment\n0,1,2,3\n0.5,1,2,3\n");
  std::vector<std::string> notices;
  const RateGroup g = read_rate_group_csv(dir.file("x.csv"), nullptr, &notices);
  EXPECT_EQ(g.channels().size(), 1u);
  ASSERT_EQ(notices.size(), 2u);
  EXPECT_NE(notices[0].find("pressure_V"), std::string::npos);
  EXPECT_NE(notices[1].find("comment"), std::string::npos);
}

// Issue 32 item 2: 100 000 unknown columns, or 100 000 metadata lines, took 32 s each to read
// (a duplicate check and a metadata look-up over all before them); now linear (0.1 s, doc/
// performance.md). The unknown columns are named up to 20 times, then counted in one notice.
TEST(RecordingCsv, AWideHeaderAndManyMetadataLinesReadInLinearTime) {
  TempDir dir("wide");
  std::string header = "time_s,position_m", row0 = "0,1", row1 = "1,1", meta;
  for (int k = 0; k < 100000; ++k) {
    header += fmt::format(",junk{}_V", k);
    row0 += ",0", row1 += ",0";
    meta += fmt::format("# key{}: {}\n", k, k);
  }
  write_text(dir.file("w.csv"), meta + header + "\n" + row0 + "\n" + row1 + "\n");
  std::vector<std::string> notices;
  Metadata m;
  const RateGroup g = read_rate_group_csv(dir.file("w.csv"), &m, &notices);
  EXPECT_EQ(g.channels().size(), 1u);
  EXPECT_EQ(m.entries().size(), 100000u);
  ASSERT_NE(m.find("key99999"), nullptr);
  EXPECT_EQ(*m.find("key99999"), "99999");
  ASSERT_EQ(notices.size(), 21u);
  EXPECT_NE(notices.back().find("99980 more columns ignored"), std::string::npos);
}

using BadCase = testing::BadInputCase;

class RecordingCsvBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(RecordingCsvBadInput, ErrorNamesFileRowAndColumn) {
  TempDir dir(std::string("bad-") + GetParam().name);
  const std::string path = dir.file(std::string(GetParam().name) + ".csv");
  write_text(path, GetParam().text);
  const std::string message = error_of([&] { read_rate_group_csv(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  testing::expect_mentions(message, GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    EveryCaseOfInterfaces1, RecordingCsvBadInput,
    ::testing::Values(
        BadCase{"no_time", "position_m,load_N\n1,2\n3,4\n", {":1", "time_s", "missing"}},
        BadCase{
            "not_increasing", "time_s,position_m\n0,1\n1,1\n1,2\n", {":4", "time_s", "increase"}},
        BadCase{"non_uniform",
                "time_s,position_m\n0,1\n1,1\n2,1\n3.1,1\n4,1\n",
                {":5", "time_s", "non-uniform"}},
        BadCase{"empty_cell",
                "# a: b\ntime_s,position_m,load_N\n0,1,2\n1,,2\n",
                {":4", "position_m", "empty"}},
        BadCase{"nan", "time_s,position_m,load_N\n0,1,2\n1,1,nan\n", {":3", "load_N", "NaN"}},
        BadCase{"text",
                "time_s,position_m,load_N\n0,1,2\n1,abc,2\n",
                {":3", "position_m", "not a number"}},
        BadCase{"ragged", "time_s,position_m,load_N\n0,1,2\n1,1\n", {":3", "ragged", "2 fields"}},
        BadCase{"below_absolute_zero",
                "time_s,temp_nut_K,temp_motor_F\n0,300,80\n1,300,-460\n",
                {":3", "temp_motor_F", "below absolute zero", "-0.18 K"}},
        BadCase{"duplicate",
                "time_s,position_m,position_m\n0,1,2\n1,1,2\n",
                {":1", "position_m", "duplicate"}},
        BadCase{"same_channel_twice",
                "time_s,position_m,position_mm\n0,1,2\n1,1,2\n",
                {":1", "position_mm", "twice"}},
        BadCase{"bad_unit", "time_s,position_ft\n0,1\n1,1\n", {":1", "position_ft", "m, mm, in"}},
        BadCase{"wrong_dimension", "time_s,load_m\n0,1\n1,1\n", {":1", "load_m", "N, kN, lbf"}},
        BadCase{"one_row", "time_s,position_m\n0,1\n", {"two data rows"}},
        BadCase{"no_header", "# only: metadata\n", {"no header"}},
        // issue 32 item 4: one corrupt load cell became a diagnosis of the nut thermocouple
        BadCase{"corrupt_load",
                "time_s,position_m,load_N\n0,1,2\n1,1,1e308\n",
                {":3", "load_N", "1e308", "beyond what any actuator's force reads"}},
        // issue 32 item 9: these said "is not a number"
        BadCase{"overflow", "time_s,position_m\n0,1\n1,1e309\n", {":3", "larger than a double"}},
        BadCase{"underflow", "time_s,position_m\n0,1\n1,1e-400\n", {":3", "smaller", "write 0"}},
        // issue 32 item 11: 300.3919 cut to 300.3 by a write that stopped
        BadCase{"cut_last_row",
                "time_s,position_m,temp_nut_K\n0,1,300.3919\n1,1,300.3919\n2,1,300.3",
                {":4", "no line end", "cut short"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(RecordingCsv, MissingFileAndMissingChannelAreNamed) {
  EXPECT_NE(
      error_of([] { read_rate_group_csv("/nonexistent/rec.csv"); }).find("/nonexistent/rec.csv"),
      std::string::npos);
  TempDir dir("missing");
  write_text(dir.file("m.csv"), "time_s,position_m\n0,1\n1,1\n");
  const Recording r = read_recording_csv({dir.file("m.csv")});
  const std::string message = error_of([&] { r.channel("current"); });
  EXPECT_NE(message.find("'current'"), std::string::npos);
  EXPECT_NE(message.find("position"), std::string::npos);  // what there is
}

TEST(RecordingCsv, JitterWithinTolerancePasses) {
  TempDir dir("jitter");
  // 3 kHz stamps rounded to 12 decimals: relative jitter ~1e-9, well inside 1e-6.
  std::string text = "time_s,position_m\n";
  for (int k = 0; k < 100; ++k) text += fmt::format("{:.12f},{}\n", k / 3000.0, k);
  write_text(dir.file("j.csv"), text);
  EXPECT_EQ(read_rate_group_csv(dir.file("j.csv")).sample_rate_hz(), 3000.0);
}

TEST(RecordingCsvWriter, UncommittedWriteLeavesNoFile) {
  TempDir dir("atomic");
  {
    RecordingCsvWriter w(dir.file("w.csv"), Metadata(), {"position"}, {*find_unit("m")}, 10.0, 0.0);
    const std::vector<double> v{1, 2, 3};
    w.write({std::span<const double>(v)});
  }  // destroyed without commit(): an interrupted producer
  EXPECT_FALSE(std::filesystem::exists(dir.file("w.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("w.csv.part")));
}

TEST(RecordingCsvWriter, WritesRequestedUnits) {
  TempDir dir("wunits");
  RateGroup g(2.0, 0.0);
  g.add(Channel{"temp_nut", "K", {273.15, 373.15}});
  write_rate_group_csv(dir.file("t.csv"), g, Metadata(), {*find_unit("F")},
                       CsvWriteOptions{10, -1, {}});
  const std::string text = testing::read_text(dir.file("t.csv"));
  EXPECT_NE(text.find("time_s,temp_nut_F\n0.0,32\n0.5,212"), std::string::npos) << text;
}

}  // namespace
}  // namespace emadiag

namespace emadiag {
namespace {

TEST(RecordingCsvWriter, FixedDecimalsRoundHalfAwayAndTrimZeros) {
  TempDir dir("fixed");
  RateGroup g(1.0, 0.0);
  g.add(Channel{"load", "N", {0.0, -0.0004, 0.0005, 1.23456, -12.3, 123456.789, 1e13, -7.0}});
  CsvWriteOptions options;
  options.decimals = {3};
  write_rate_group_csv(dir.file("f.csv"), g, Metadata(), {}, options);
  EXPECT_EQ(testing::read_text(dir.file("f.csv")),
            "time_s,load_N\n0.0,0.0\n1.0,0.0\n2.0,0.001\n3.0,1.235\n4.0,-12.3\n5.0,123456.789\n"
            "6.0,10000000000000\n7.0,-7.0\n");
  // What was written reads back to within half a unit of the last decimal.
  const RateGroup back = read_rate_group_csv(dir.file("f.csv"), nullptr, nullptr, any_magnitude());
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_NEAR(back.channel("load").samples[k], g.channel("load").samples[k], 0.0005 + 1e-12);
}

}  // namespace
}  // namespace emadiag
