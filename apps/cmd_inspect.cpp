// emadiag inspect --data REC.csv|REC.mat [--json OUT]: validates a recording and describes it.
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <span>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "lib/io/recording_csv.h"
#include "lib/io/recording_mat.h"

namespace emadiag::cli {
namespace {

// What inspect says of one rate group: its clock and each channel's range and mean (SI).
struct GroupSummary {
  std::vector<std::string> names, units;
  std::vector<double> lo, hi, sum;
  std::size_t rows = 0;
  double rate = 0.0, first = 0.0, last = 0.0;

  void start(std::vector<std::string> channel_names, std::vector<std::string> channel_units,
             double sample_rate_hz) {
    names = std::move(channel_names);
    units = std::move(channel_units);
    rate = sample_rate_hz;
    lo.assign(names.size(), std::numeric_limits<double>::infinity());
    hi.assign(names.size(), -std::numeric_limits<double>::infinity());
    sum.assign(names.size(), 0.0);
  }
  // Rows stamped `first_s` to `last_s`; columns[k] holds channel k's values.
  void add(double first_s, double last_s, const std::vector<std::span<const double>>& columns) {
    if (columns.empty() || columns.front().empty()) return;
    if (rows == 0) first = first_s;
    last = last_s;
    rows += columns.front().size();
    for (std::size_t k = 0; k < names.size(); ++k)
      for (double v : columns[k]) {
        lo[k] = std::min(lo[k], v);
        hi[k] = std::max(hi[k], v);
        sum[k] += v;
      }
  }
};

// A CSV streams through in chunks; a MAT-file is read whole, one summary per rate group.
std::vector<GroupSummary> summarize(const std::string& path, Metadata& metadata,
                                    std::vector<std::string>& notices) {
  std::vector<GroupSummary> out;
  if (is_mat_path(path)) {
    const Recording r = read_recording_mat(path, &notices);
    metadata = r.metadata;
    for (const RateGroup& g : r.groups) {
      GroupSummary& s = out.emplace_back();
      std::vector<std::string> names, units;
      std::vector<std::span<const double>> columns;
      for (const Channel& c : g.channels()) {
        names.push_back(c.name);
        units.push_back(c.unit);
        columns.emplace_back(c.samples);
      }
      s.start(names, units, g.sample_rate_hz());
      s.add(g.time(0), g.time(g.size() - 1), columns);
    }
    return out;
  }
  RecordingCsvReader reader(path);
  GroupSummary& s = out.emplace_back();
  s.start(reader.channel_names(), reader.channel_units(), reader.sample_rate_hz());
  CsvChunk chunk;
  while (reader.read(65536, chunk))
    s.add(chunk.time_s.front(), chunk.time_s.back(),
          std::vector<std::span<const double>>(chunk.columns.begin(), chunk.columns.end()));
  metadata = reader.metadata();
  notices = reader.notices();
  return out;
}

}  // namespace

void add_inspect(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("inspect", "validate a recording (CSV or .mat) and describe its channels");
  static std::string data, json;
  cmd->add_option("--data", data, "recording CSV or MAT-file (doc/formats.md)")->required();
  cmd->add_option("--json", json, "write the description as JSON");
  cmd->callback([]() {
    Metadata metadata;
    std::vector<std::string> notices;
    const std::vector<GroupSummary> groups = summarize(data, metadata, notices);
    for (const std::string& notice : notices) fmt::print(stderr, "notice: {}\n", notice);
    nlohmann::json described = nlohmann::json::array();
    for (const GroupSummary& g : groups) {
      const double duration = static_cast<double>(g.rows) / g.rate;
      fmt::print(
          "{}: {} rows, {:g} Hz, {:.6g} s (t = {:g} .. {:g} s), {} channels (values in SI)\n", data,
          g.rows, g.rate, duration, g.first, g.last, g.names.size());
      if (&g == &groups.front())
        for (const auto& [k, v] : metadata.entries()) fmt::print("  # {}: {}\n", k, v);
      fmt::print("  {:<14} {:<6} {:>14} {:>14} {:>14}\n", "channel", "unit", "min", "max", "mean");
      nlohmann::json channels = nlohmann::json::object();
      for (std::size_t k = 0; k < g.names.size(); ++k) {
        const double mean = g.sum[k] / static_cast<double>(g.rows);
        fmt::print("  {:<14} {:<6} {:>14.6g} {:>14.6g} {:>14.6g}\n", g.names[k], g.units[k],
                   g.lo[k], g.hi[k], mean);
        channels[g.names[k]] = {
            {"unit", g.units[k]}, {"min", g.lo[k]}, {"max", g.hi[k]}, {"mean", mean}};
      }
      described.push_back({{"sample_rate_hz", g.rate},
                           {"duration_s", duration},
                           {"rows", g.rows},
                           {"channels", channels}});
    }
    if (!json.empty()) {
      nlohmann::json meta = nlohmann::json::object();
      for (const auto& [k, v] : metadata.entries()) meta[k] = v;
      // The first group's keys at the top, as for a single-group CSV; every group under "groups".
      nlohmann::json out = described.front();
      out["metadata"] = meta;
      if (groups.size() > 1) out["groups"] = described;
      write_json(json, out);
    }
  });
}

}  // namespace emadiag::cli
