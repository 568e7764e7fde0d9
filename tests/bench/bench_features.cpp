// The papers' features (classifier/paper_features.h) on one 180 s scenario, streamed from memory
// in the simulator's 0.5 s chunks, against a numpy peer in the same run that computes the same
// window statistics by per-hop sums (tests/bench/numpy_features_peer.py). Prints the best of 20
// runs of each and the largest relative difference between their statistics.
//   bench_features DIR     (DIR receives the channels as float64 files for the peer)
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "classifier/paper_features.h"
#include "datasets/scenarios.h"
#include "lib/io/recording_sink.h"

using namespace emadiag;

namespace {

// The recording through the extractor, each group in chunks of 0.5 s, the groups interleaved.
std::vector<PaperWindowStatistics> extract(const Recording& r) {
  std::vector<RateGroupLayout> layout;
  for (const RateGroup& g : r.groups) {
    RateGroupLayout l{"", g.sample_rate_hz(), {}, {}};
    for (const Channel& c : g.channels()) l.names.push_back(c.name), l.si_units.push_back("");
    layout.push_back(l);
  }
  PaperFeatureExtractor x;
  x.begin(r.metadata, layout);
  std::vector<std::size_t> at(r.groups.size(), 0);
  for (bool more = true; more;) {
    more = false;
    for (std::size_t g = 0; g < r.groups.size(); ++g) {
      const RateGroup& G = r.groups[g];
      const std::size_t rows = G.channels().front().samples.size();
      const auto chunk = static_cast<std::size_t>(0.5 * G.sample_rate_hz());
      const std::size_t n = std::min(chunk, rows - at[g]);
      if (n == 0) continue;
      std::vector<std::span<const double>> columns;
      for (const Channel& c : G.channels()) columns.emplace_back(c.samples.data() + at[g], n);
      x.write(g, columns);
      at[g] += n;
      more = true;
    }
  }
  x.end();
  return x.windows();
}

void write_f64(const std::string& path, const std::vector<double>& v) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * 8));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: bench_features DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  Scenario s = parse_scenario("sine-spring-high-spall");
  const Recording r = simulate_recording(scenario_config(s, 1, {}));
  double best = INFINITY;
  std::vector<PaperWindowStatistics> w;
  for (int run = 0; run < 20; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    w = extract(r);
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::size_t samples = 0;
  for (const RateGroup& g : r.groups)
    samples += g.channels().size() * g.channels().front().samples.size();
  fmt::print(
      "emadiag paper features, {:.0f} s, {} windows, {:.1f} M values: best of 20 {:.2f} ms\n",
      s.duration_s, w.size(), 1e-6 * static_cast<double>(samples), 1e3 * best);

  // the peer: the seven channels it reads, each with its group's rate
  std::string rates;
  for (const char* c :
       {"temp_nut", "temp_motor", "accel_x", "accel_y", "accel_z", "position", "load"}) {
    const RateGroup* g = r.group_of(c);
    write_f64(dir + "/" + c + ".f64", g->channel(c).samples);
    rates += fmt::format("{} {}\n", c, g->sample_rate_hz());
  }
  std::ofstream(dir + "/rates.txt") << rates;
  {
    std::ofstream out(dir + "/emadiag_windows.csv");
    for (const PaperWindowStatistics& x : w)
      out << fmt::format("{},{},{},{},{},{},{},{},{}\n", x.temp_nut_mean, x.temp_motor_mean,
                         x.temp_nut_slope, x.temp_motor_slope, x.sd_x, x.sd_y, x.sd_z, x.lpi, x.fi);
  }
  std::fflush(stdout);
  const std::string cmd = fmt::format("/usr/bin/python3 {}/tests/bench/numpy_features_peer.py {}",
                                      EMADIAG_SOURCE_DIR, dir);
  if (std::system(cmd.c_str()) == 0) return 0;
  fmt::print("(the numpy peer needs python3-numpy; or its statistics differ from ours: above)\n");
  return 1;
}
