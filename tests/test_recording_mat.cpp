// Recording MAT-files (lib/io/recording_mat.h): exact round trips in v5 and v7.3, the layouts
// MATLAB users make, and bad files refused with the file, variable and element named.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <sstream>

#include "lib/io/column_mapping.h"
#include "lib/io/mapped_csv.h"
#include "lib/io/recording_mat.h"
#include "lib/random.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

using testing::error_of;
using testing::TempDir;

RateGroup random_group(std::size_t rows, double rate, double start, std::uint64_t seed) {
  Rng rng(seed);
  RateGroup g(rate, start);
  const std::pair<const char*, const char*> channels[] = {
      {"position", "m"}, {"current", "A"}, {"load", "N"}, {"temp_nut", "K"}};  // canonical order
  for (const auto& [name, unit] : channels) {
    Channel c{name, unit, {}};
    for (std::size_t k = 0; k < rows; ++k)
      c.samples.push_back(name == std::string("temp_nut")
                              ? 300.0 + rng.normal()
                              : rng.normal() * std::pow(10.0, rng.uniform(-6, 1)));
    g.add(std::move(c));
  }
  return g;
}

void expect_identical(const RateGroup& a, const RateGroup& b) {
  EXPECT_EQ(a.sample_rate_hz(), b.sample_rate_hz());
  EXPECT_EQ(a.start_time_s(), b.start_time_s());
  ASSERT_EQ(a.channels().size(), b.channels().size());
  for (std::size_t c = 0; c < a.channels().size(); ++c) {
    EXPECT_EQ(a.channels()[c].name, b.channels()[c].name);
    EXPECT_EQ(a.channels()[c].unit, b.channels()[c].unit);
    ASSERT_EQ(a.channels()[c].samples.size(), b.channels()[c].samples.size());
    for (std::size_t k = 0; k < a.size(); ++k)
      ASSERT_EQ(a.channels()[c].samples[k], b.channels()[c].samples[k])
          << a.channels()[c].name << " sample " << k;
  }
}

struct MatCase {
  const char* name;
  MatFileVersion version;
  bool compress;
  friend void PrintTo(const MatCase& c, std::ostream* os) { *os << c.name; }
};

class MatRoundTrip : public ::testing::TestWithParam<MatCase> {};

TEST_P(MatRoundTrip, IsBitExactWithMetadataInOrder) {
  TempDir dir("mat-roundtrip");
  Recording r;
  r.groups.push_back(random_group(7001, 3000.0, 12.5, 3));
  r.metadata.set("scenario", "sine-spring-low-ball_jam");
  r.metadata.set("fault_onset_s", "90");
  r.metadata.set("note", "nut at 80 °F, backlash 12 µm");  // UTF-8 kept
  r.metadata.set("empty", "");
  MatWriteOptions o;
  o.version = GetParam().version;
  o.compress = GetParam().compress;
  write_recording_mat(dir.file("a.mat"), r, o);
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.mat.part")));
  const Recording back = read_recording_mat(dir.file("a.mat"));
  ASSERT_EQ(back.groups.size(), 1u);
  expect_identical(r.groups[0], back.groups[0]);
  EXPECT_EQ(back.metadata.entries(), r.metadata.entries());
}

INSTANTIATE_TEST_SUITE_P(Versions, MatRoundTrip,
                         ::testing::Values(MatCase{"v5_zlib", MatFileVersion::kV5, true},
                                           MatCase{"v5_plain", MatFileVersion::kV5, false},
                                           MatCase{"v73_zlib", MatFileVersion::kV73, true},
                                           MatCase{"v73_plain", MatFileVersion::kV73, false}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(RecordingMat, SeveralRateGroupsGoInStructsAndComeBackInOrder) {
  TempDir dir("mat-groups");
  Recording r;
  r.groups.push_back(random_group(3000, 3000.0, 0.0, 5));
  r.groups.push_back(random_group(24000, 24000.0, 0.0, 6));
  for (MatFileVersion v : {MatFileVersion::kV5, MatFileVersion::kV73}) {
    MatWriteOptions o;
    o.version = v;
    write_recording_mat(dir.file("two.mat"), r, o);
    const Recording back = read_recording_file(dir.file("two.mat"));
    ASSERT_EQ(back.groups.size(), 2u);
    expect_identical(r.groups[0], back.groups[0]);
    expect_identical(r.groups[1], back.groups[1]);
    // The structs are named by their rate, for MATLAB users (s.rate_24000Hz.current_A).
    mat_t* mat = Mat_Open(dir.file("two.mat").c_str(), MAT_ACC_RDONLY);
    ASSERT_NE(mat, nullptr);
    matvar_t* info = Mat_VarReadInfo(mat, "rate_24000Hz");
    EXPECT_NE(info, nullptr);
    Mat_VarFree(info);
    Mat_Close(mat);
  }
}

TEST(RecordingMat, PaperUnitsAreWrittenInTheVariableNamesAndConvertedBack) {
  TempDir dir("mat-units");
  Recording r;
  r.groups.push_back(random_group(100, 3000.0, 0.0, 9));
  MatWriteOptions o;
  o.units.emplace("temp_nut", *find_unit("F"));
  o.units.emplace("load", *find_unit("lbf"));
  write_recording_mat(dir.file("u.mat"), r, o);
  mat_t* mat = Mat_Open(dir.file("u.mat").c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  matvar_t* t = Mat_VarRead(mat, "temp_nut_F");
  ASSERT_NE(t, nullptr);
  // 300 K is 80.33 degF: the file holds the paper's unit.
  EXPECT_NEAR(static_cast<const double*>(t->data)[0],
              (r.groups[0].channel("temp_nut").samples[0] - 273.15) * 1.8 + 32.0, 1e-9);
  Mat_VarFree(t);
  Mat_Close(mat);
  const Recording back = read_recording_mat(dir.file("u.mat"));
  for (const char* name : {"temp_nut", "load"})
    for (std::size_t k = 0; k < 100; ++k)
      EXPECT_NEAR(back.groups[0].channel(name).samples[k], r.groups[0].channel(name).samples[k],
                  1e-12 * std::abs(r.groups[0].channel(name).samples[k]))
          << name;
}

// Writes variables the way a MATLAB user's script would (`save('rec.mat', ...)`).
class UserMatFile {
 public:
  explicit UserMatFile(const std::string& path, enum mat_ft version = MAT_FT_MAT5)
      : mat_(Mat_CreateVer(path.c_str(), nullptr, version)) {
    EXPECT_NE(mat_, nullptr);
  }
  ~UserMatFile() { close(); }
  void close() {
    if (mat_) Mat_Close(mat_);
    mat_ = nullptr;
  }
  template <class T>
  void numbers(const char* name, std::vector<T> x, matio_classes c, matio_types t,
               bool row = false) {
    size_t dims[2] = {row ? 1 : x.size(), row ? x.size() : 1};
    write(Mat_VarCreate(name, c, t, 2, dims, x.data(), 0));
  }
  void matrix(const char* name, std::size_t rows, std::size_t cols) {
    matrix(name, rows, cols, std::vector<double>(rows * cols, 1.0));
  }
  // Column-major, as MATLAB stores a matrix.
  void matrix(const char* name, std::size_t rows, std::size_t cols, std::vector<double> x) {
    size_t dims[2] = {rows, cols};
    write(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, x.data(), 0));
  }
  void text(const char* name, const std::string& s) { write(char_var(name, s)); }
  // metadata = struct('scenario', '...', 'load', 20)
  void metadata_struct(const std::string& scenario, double load) {
    const char* fields[] = {"scenario", "load", nullptr};
    size_t one[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct2("metadata", 2, one, fields);
    Mat_VarSetStructFieldByName(s, "scenario", 0, char_var(nullptr, scenario));
    Mat_VarSetStructFieldByName(
        s, "load", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &load, 0));
    write(s);
  }

 private:
  static matvar_t* char_var(const char* name, const std::string& s) {
    size_t dims[2] = {1, s.size()};
    return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
  }
  void write(matvar_t* v) {
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(Mat_VarWrite(mat_, v, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(v);
  }
  mat_t* mat_;
};

std::vector<double> stamps(std::size_t n, double rate) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) / rate;
  return t;
}

TEST(RecordingMat, ReadsRowVectorsOtherClassesScalarsAndAStructOfMetadata) {
  TempDir dir("mat-user");
  const std::string path = dir.file("user.mat");
  {
    UserMatFile f(path);
    f.numbers("time_s", stamps(300, 3000.0), MAT_C_DOUBLE, MAT_T_DOUBLE, /*row=*/true);
    std::vector<std::int16_t> mm(300);
    for (std::size_t k = 0; k < mm.size(); ++k) mm[k] = static_cast<std::int16_t>(k) - 150;
    f.numbers("position_mm", mm, MAT_C_INT16, MAT_T_INT16);
    f.numbers("current_A", std::vector<float>(300, 1.25f), MAT_C_SINGLE, MAT_T_SINGLE);
    f.numbers("load_N", std::vector<double>{392.0}, MAT_C_DOUBLE, MAT_T_DOUBLE);
    f.text("operator", "J. Doe");
    f.numbers("gain", std::vector<double>{3.0}, MAT_C_DOUBLE, MAT_T_DOUBLE);
    f.metadata_struct("rig-a", 20.0);
  }
  std::vector<std::string> notices;
  const Recording r = read_recording_file(path, &notices);
  ASSERT_EQ(r.groups.size(), 1u);
  const RateGroup& g = r.groups[0];
  EXPECT_EQ(g.sample_rate_hz(), 3000.0);
  EXPECT_EQ(g.size(), 300u);
  EXPECT_DOUBLE_EQ(g.channel("position").samples[0], -0.150);
  EXPECT_DOUBLE_EQ(g.channel("position").samples[299], 0.149);
  EXPECT_EQ(g.channel("current").samples[7], 1.25);
  EXPECT_EQ(g.channel("load").samples.size(), 300u);
  EXPECT_EQ(g.channel("load").samples[299], 392.0);
  ASSERT_NE(r.metadata.find("scenario"), nullptr);
  EXPECT_EQ(*r.metadata.find("scenario"), "rig-a");
  EXPECT_EQ(*r.metadata.find("load"), "20");
  std::string all;
  for (const std::string& n : notices) all += n + "\n";
  EXPECT_NE(all.find("'load_N': a scalar: the channel held constant at 392 N"), std::string::npos)
      << all;
  EXPECT_NE(all.find("'operator'"), std::string::npos) << all;
  EXPECT_NE(all.find("'gain': no known unit suffix"), std::string::npos) << all;
}

struct BadMat {
  const char* name;
  void (*make)(UserMatFile&);
  std::vector<const char*> must_mention;
  friend void PrintTo(const BadMat& c, std::ostream* os) { *os << c.name; }
};

class RecordingMatRefuses : public ::testing::TestWithParam<BadMat> {};

TEST_P(RecordingMatRefuses, NamingTheFileVariableAndElement) {
  TempDir dir("mat-bad");
  const std::string path = dir.file("bad.mat");
  {
    UserMatFile f(path);
    GetParam().make(f);
  }
  const std::string message = error_of([&] { read_recording_file(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  for (const char* word : GetParam().must_mention)
    EXPECT_NE(message.find(word), std::string::npos) << "'" << word << "' not in: " << message;
}

void good_time(UserMatFile& f) {
  f.numbers("time_s", stamps(10, 100.0), MAT_C_DOUBLE, MAT_T_DOUBLE);
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, RecordingMatRefuses,
    ::testing::Values(
        BadMat{"no_time",
               [](UserMatFile& f) {
                 f.numbers("position_m", std::vector<double>(10, 0.0), MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'time_s'", "missing"}},
        BadMat{"nan",
               [](UserMatFile& f) {
                 good_time(f);
                 std::vector<double> x(10, 0.0);
                 x[2] = NAN;
                 f.numbers("position_m", x, MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'position_m', element 3", "NaN"}},
        BadMat{"time_back",
               [](UserMatFile& f) {
                 std::vector<double> t = stamps(10, 100.0);
                 t[4] = t[3];
                 f.numbers("time_s", t, MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'time_s', element 5", "increase strictly"}},
        BadMat{"time_gap",
               [](UserMatFile& f) {
                 std::vector<double> t = stamps(10, 100.0);
                 for (std::size_t k = 6; k < t.size(); ++k) t[k] += 0.01;
                 f.numbers("time_s", t, MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'time_s', element 7"}},
        BadMat{"matrix",
               [](UserMatFile& f) {
                 good_time(f);
                 f.matrix("current_A", 10, 3);
               },
               {"'current_A'", "10 x 3 matrix", "import --map"}},
        BadMat{"length",
               [](UserMatFile& f) {
                 good_time(f);
                 f.numbers("current_A", std::vector<double>(9, 0.0), MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'current_A'", "9 values; time_s has 10"}},
        BadMat{"unit",
               [](UserMatFile& f) {
                 good_time(f);
                 f.numbers("position_furlong", std::vector<double>(10, 0.0), MAT_C_DOUBLE,
                           MAT_T_DOUBLE);
               },
               {"'position_furlong'", "unknown unit suffix", "mm"}},
        BadMat{"wrong_dimension",
               [](UserMatFile& f) {
                 good_time(f);
                 f.numbers("position_N", std::vector<double>(10, 0.0), MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'position_N'", "force unit"}},
        BadMat{"below_absolute_zero",
               [](UserMatFile& f) {
                 good_time(f);
                 f.numbers("temp_nut_K", std::vector<double>(10, -1.0), MAT_C_DOUBLE, MAT_T_DOUBLE);
               },
               {"'temp_nut_K', element 1", "absolute zero"}},
        BadMat{"text_time",
               [](UserMatFile& f) { f.text("time_s", "0 1 2"); },
               {"'time_s'", "char variable"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(RecordingMat, ATextFileNamedMatIsNotAMatFile) {
  TempDir dir("mat-text");
  testing::write_text(dir.file("x.mat"), "time_s,position_m\n0,0\n1,0\n");
  const std::string message = error_of([&] { read_recording_file(dir.file("x.mat")); });
  EXPECT_NE(message.find("x.mat: not a MAT-file"), std::string::npos) << message;
  EXPECT_NE(error_of([&] { read_recording_file(dir.file("none.mat")); }).find("none.mat"),
            std::string::npos);
}

TEST(RecordingMat, AFailedWriteKeepsTheOldFileAndLeavesNoPart) {
  TempDir dir("mat-fail");
  Recording good;
  good.groups.push_back(random_group(50, 100.0, 0.0, 1));
  write_recording_mat(dir.file("r.mat"), good);
  const std::string before = testing::read_text(dir.file("r.mat"));
  Recording bad = good;
  bad.groups[0].channels()[0].unit = "parsec";  // not an SI unit: a precondition, checked
  EXPECT_THROW(write_recording_mat(dir.file("r.mat"), bad), std::logic_error);
  EXPECT_EQ(testing::read_text(dir.file("r.mat")), before);
  EXPECT_FALSE(std::filesystem::exists(dir.file("r.mat.part")));
  const std::string message =
      error_of([&] { write_recording_mat(dir.file("no/such/dir/r.mat"), good); });
  EXPECT_NE(message.find("no/such/dir/r.mat.part: cannot create the file"), std::string::npos)
      << message;
}

// The Cranfield rig's original files hold a matrix per test (set point, position error, current,
// at 25 Hz, no time column): read through the column mapping, each matrix is a recording, and
// its samples equal those of the same numbers imported from a CSV.
TEST(MappedMat, AMatrixPerTestIsARecordingEqualToTheCsvImport) {
  TempDir dir("mat-mapped");
  Rng rng(4);
  const std::size_t rows = 324;
  std::vector<std::vector<double>> tests(2);
  std::string csv = "time,set_point,position_error,current,test\n";
  for (std::size_t t = 0; t < tests.size(); ++t) {
    tests[t].resize(rows * 3);
    for (std::size_t k = 0; k < rows; ++k) {
      tests[t][k] = 20.0 + 0.96 * static_cast<double>(k) + 0.01 * rng.normal();
      tests[t][rows + k] = 0.5 * rng.normal();
      tests[t][2 * rows + k] = 0.35 + std::abs(rng.normal());
      csv += fmt::format("{},{},{},{},{}\n", static_cast<double>(k) * 0.04, tests[t][k],
                         tests[t][rows + k], tests[t][2 * rows + k], t + 1);
    }
  }
  {
    UserMatFile f(dir.file("rig.mat"));
    f.matrix("test1", rows, 3, tests[0]);
    f.matrix("test2", rows, 3, tests[1]);
    f.numbers("load", std::vector<double>{20.0}, MAT_C_DOUBLE, MAT_T_DOUBLE);
  }
  testing::write_text(dir.file("rig.csv"), csv);
  ColumnMapping m;
  m.time_column = "time";
  for (const char* spec :
       {"position_cmd_mm=set_point", "position_mm=set_point - position_error", "current_A=current"})
    add_channel_spec(m, spec, "the test");
  m.rate_hz = 25.0;
  m.matrix_columns = {"set_point", "position_error", "current"};
  const std::vector<MappedRecording> from_mat = read_mapped_mat(dir.file("rig.mat"), m);
  m.segment_by = "test";
  const std::vector<MappedRecording> from_csv = read_mapped_csv(dir.file("rig.csv"), m);
  ASSERT_EQ(from_mat.size(), 2u);
  ASSERT_EQ(from_csv.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) {
    EXPECT_EQ(from_mat[t].label, fmt::format("variable=test{}", t + 1));
    EXPECT_EQ(from_mat[t].first_line, 1);
    EXPECT_EQ(from_mat[t].last_line, static_cast<long>(rows));
    const Recording& r = from_mat[t].recording;
    EXPECT_EQ(*r.metadata.find("variable"), fmt::format("test{}", t + 1));
    EXPECT_EQ(*r.metadata.find("load"), "20");
    expect_identical(from_csv[t].recording.groups[0], r.groups[0]);
    EXPECT_EQ(r.groups[0].sample_rate_hz(), 25.0);
    EXPECT_DOUBLE_EQ(r.groups[0].channel("position").samples[5],
                     1e-3 * (tests[t][5] - tests[t][rows + 5]));
  }
  // A matrix of another shape than the mapping names is refused by name.
  {
    UserMatFile f(dir.file("wide.mat"));
    f.matrix("test1", 10, 4);
  }
  const std::string message = error_of([&] { read_mapped_mat(dir.file("wide.mat"), m); });
  EXPECT_NE(
      message.find("variable 'test1' is a 10 x 4 matrix; the mapping's [matrix] columns names 3"),
      std::string::npos)
      << message;
}

// The same on the real rig's data (C. Ruiz-Carcel and A. Starr, Cranfield; tests/data/cranfield):
// two motion cycles laid out as the original files hold them, a matrix per cycle without a time
// column, import as the published CSV does, the derived motor speed included.
TEST(MappedMat, TheRigsCyclesAsMatricesImportAsTheirCsvDoes) {
  TempDir dir("mat-rig");
  const std::string csv =
      std::string(EMADIAG_SOURCE_DIR) + "/tests/data/cranfield/normal_2cycles.csv";
  std::istringstream in(testing::read_text(csv));
  std::string line;
  std::getline(in,
               line);  // set_point,position_error,current,profile,load,run,fault_type,group,time
  std::vector<std::vector<double>> cycles(2);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 9u) << line;
    const std::size_t group = cells[7] == "1" ? 0 : 1;  // groups 1 and 51
    for (int c = 0; c < 3; ++c)
      cycles[group].push_back(std::stod(cells[static_cast<std::size_t>(c)]));
  }
  {
    UserMatFile f(dir.file("normal.mat"));
    for (std::size_t g = 0; g < cycles.size(); ++g) {
      // Rows were pushed row by row: transpose to MATLAB's column-major storage.
      const std::size_t rows = cycles[g].size() / 3;
      std::vector<double> x(cycles[g].size());
      for (std::size_t k = 0; k < rows; ++k)
        for (std::size_t c = 0; c < 3; ++c) x[c * rows + k] = cycles[g][k * 3 + c];
      f.matrix(g == 0 ? "cycle1" : "cycle2", rows, 3, x);
    }
  }
  ColumnMapping m =
      read_column_mapping(std::string(EMADIAG_SOURCE_DIR) + "/doc/mappings/cranfield.toml");
  m.constants.clear();
  m.channels.erase(std::remove_if(m.channels.begin(), m.channels.end(),
                                  [](const MappedChannel& c) { return c.channel == "load"; }),
                   m.channels.end());
  m.metadata_columns.clear();
  set_velocity_from(m, "position_cmd", 5.0, "the test");
  const std::vector<MappedRecording> from_csv = read_mapped_csv(csv, m);
  m.segment_by.clear();
  m.rate_hz = 25.0;
  m.matrix_columns = {"set_point", "position_error", "current"};
  const std::vector<MappedRecording> from_mat = read_mapped_mat(dir.file("normal.mat"), m);
  ASSERT_EQ(from_csv.size(), 2u);
  ASSERT_EQ(from_mat.size(), 2u);
  for (std::size_t g = 0; g < 2; ++g) {
    EXPECT_EQ(from_mat[g].label, fmt::format("variable=cycle{}", g + 1));
    expect_identical(from_csv[g].recording.groups[0], from_mat[g].recording.groups[0]);
  }
}

}  // namespace
}  // namespace emadiag
