// Recording formats side by side (doc/performance.md): one scenario of the test stand, 180 s at
// 3 kHz and 24 kHz in the paper's units, written and read back as CSV (the formats `simulate`
// uses) and as MAT-files (v5 and v7.3, with and without zlib). Prints a markdown table of the
// files' sizes and the best of three write and read times, and checks every read equals the
// recording to the CSV's written precision (a MAT-file: exactly, in SI).
//   bench_recording_formats DIR [SECONDS]
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "datasets/scenarios.h"
#include "datasets/test_stand.h"
#include "lib/io/recording_mat.h"
#include "lib/io/recording_sink.h"

using namespace emadiag;

namespace {

double best_of_three(const std::function<void()>& f) {
  double best = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

std::uintmax_t size_of(const std::vector<std::string>& paths) {
  std::uintmax_t n = 0;
  for (const std::string& p : paths) n += std::filesystem::file_size(p);
  return n;
}

// The largest relative difference between the recording and what was read back.
double largest_difference(const Recording& a, const std::vector<Recording>& b) {
  double worst = 0.0;
  for (std::size_t g = 0; g < a.groups.size(); ++g)
    for (const Channel& c : a.groups[g].channels()) {
      const auto& back = b[g].groups[0].channel(c.name).samples;
      if (back.size() != c.samples.size()) return INFINITY;
      for (std::size_t k = 0; k < back.size(); ++k)
        worst = std::max(worst,
                         std::abs(back[k] - c.samples[k]) / std::max(1e-3, std::abs(c.samples[k])));
    }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: bench_recording_formats DIR [SECONDS]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const double seconds = argc > 2 ? std::atof(argv[2]) : 180.0;
  std::filesystem::create_directories(dir);
  Scenario s = parse_scenario("sine-spring-high-ball_jam");
  s.duration_s = seconds;
  s.onset_s = seconds / 2;
  MemoryRecordingSink memory;
  simulate_test_stand(scenario_config(s, 1), memory);
  const Recording& r = memory.recording();
  const auto formats = test_stand_csv_formats(/*paper_units=*/true);
  std::size_t values = 0;
  for (const RateGroup& g : r.groups) values += g.size() * (g.channels().size() + 1);
  fmt::print("{} s of {}: {} values ({:.1f} MB as doubles)\n\n", seconds, s.name(), values,
             8e-6 * static_cast<double>(values));
  fmt::print(
      "| format | size | write | read | largest difference read back |\n|---|---|---|---|---|\n");

  const auto row = [&](const std::string& name,
                       const std::function<std::vector<std::string>()>& write,
                       const std::function<Recording(const std::string&)>& read) {
    std::vector<std::string> paths;
    const double w = best_of_three([&] { paths = write(); });
    std::vector<Recording> back;
    const double rd = best_of_three([&] {
      back.clear();
      for (const std::string& p : paths) back.push_back(read(p));
    });
    fmt::print("| {} | {:.1f} MB | {:.2f} s | {:.2f} s | {:.1e} |\n", name,
               1e-6 * static_cast<double>(size_of(paths)), w, rd, largest_difference(r, back));
    std::fflush(stdout);
    for (const std::string& p : paths) std::filesystem::remove(p);
  };
  const auto replay = [&](RecordingSink& sink) {
    std::vector<RateGroupLayout> layouts;
    for (std::size_t g = 0; g < r.groups.size(); ++g) {
      RateGroupLayout l{g == 0 ? "3k" : "24k", r.groups[g].sample_rate_hz(), {}, {}};
      for (const Channel& c : r.groups[g].channels())
        l.names.push_back(c.name), l.si_units.push_back(c.unit);
      layouts.push_back(l);
    }
    sink.begin(r.metadata, layouts);
    for (std::size_t g = 0; g < r.groups.size(); ++g) {
      std::vector<std::span<const double>> cols;
      for (const Channel& c : r.groups[g].channels()) cols.emplace_back(c.samples);
      sink.write(g, cols);
    }
    sink.end();
  };
  row(
      "CSV (simulate's decimals)",
      [&] {
        CsvRecordingSink sink(dir, "bench", formats);
        replay(sink);
        return sink.paths();
      },
      [](const std::string& p) { return read_recording_csv({p}); });
  for (const auto& [name, version, zlib] :
       {std::tuple{"MAT v5, zlib", MatFileVersion::kV5, true},
        std::tuple{"MAT v5, uncompressed (simulate --format mat)", MatFileVersion::kV5, false},
        std::tuple{"MAT v7.3 (HDF5), zlib", MatFileVersion::kV73, true},
        std::tuple{"MAT v7.3 (HDF5), uncompressed", MatFileVersion::kV73, false}}) {
    MatWriteOptions o;
    o.version = version;
    o.compress = zlib;
    row(
        name,
        [&] {
          MatRecordingSink sink(dir, "bench", formats, o);
          replay(sink);
          return sink.paths();
        },
        [](const std::string& p) { return read_recording_mat(p); });
  }
  return 0;
}
