// emadiag import --data LOG.csv|LOG.mat [--map MAP.toml] [--column ...] --out DIR: a logger's or
// spreadsheet's CSV, or a MAT-file's tables, read through a column mapping
// (lib/io/column_mapping.h), written as recordings every other command reads (doc/your-data.md).
#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "lib/io/column_mapping.h"
#include "lib/io/mapped_csv.h"
#include "lib/io/output_directory.h"
#include "lib/io/recording_csv.h"
#include "lib/io/recording_mat.h"

namespace emadiag::cli {
namespace {

struct ImportOptions {
  std::string data, map, out, json, time, segment_by;
  std::vector<std::string> columns, constants, select, metadata;
  std::string velocity_from;
  double from_s = NAN, to_s = NAN, max_time_jitter = NAN, lead_mm = NAN;
  bool resample = false;
};

ColumnMapping mapping_of(const ImportOptions& o) {
  ColumnMapping m = o.map.empty() ? ColumnMapping{} : read_column_mapping(o.map);
  if (o.map.empty()) m.source = "the options";
  if (!o.time.empty()) set_time_spec(m, o.time, "--time");
  for (const std::string& c : o.columns) add_channel_spec(m, c, "--column " + c);
  for (const std::string& c : o.constants) add_constant_spec(m, c, "--constant " + c);
  for (const std::string& s : o.select) add_selector_spec(m, s, "--select " + s);
  for (const std::string& c : o.metadata) m.metadata_columns.push_back(c);
  if (!o.segment_by.empty()) m.segment_by = o.segment_by;
  if (!std::isnan(o.from_s)) m.from_s = o.from_s;
  if (!std::isnan(o.to_s)) m.to_s = o.to_s;
  if (!std::isnan(o.max_time_jitter)) m.max_time_jitter = o.max_time_jitter;
  if (o.resample) m.resample = true;
  if (!o.velocity_from.empty())
    set_velocity_from(m, o.velocity_from, std::isnan(o.lead_mm) ? 0.0 : o.lead_mm,
                      "--velocity-from");
  return m;
}

// Each channel in the unit the mapping gave it, so the written file reads as the user's.
std::vector<Unit> units_of(const ColumnMapping& m, const RateGroup& g) {
  std::vector<Unit> units;
  for (const Channel& c : g.channels()) {
    std::optional<Unit> unit;
    for (const MappedChannel& mc : m.channels)
      if (mc.channel == c.name) unit = mc.unit;
    for (const ConstantChannel& cc : m.constants)
      if (cc.channel == c.name) unit = cc.unit;
    units.push_back(unit ? *unit : *find_unit(c.unit));  // a derived channel: in SI
  }
  return units;
}

void run_import(const ImportOptions& o) {
  const ColumnMapping m = mapping_of(o);
  create_output_directory("--out", o.out);
  std::vector<std::string> notices;
  const std::vector<MappedRecording> recordings = is_mat_path(o.data)
                                                      ? read_mapped_mat(o.data, m, &notices)
                                                      : read_mapped_csv(o.data, m, &notices);
  for (const std::string& n : notices) fmt::print(stderr, "notice: {}\n", n);
  const std::string stem = std::filesystem::path(o.data).stem().string();
  nlohmann::json written = nlohmann::json::array();
  for (const MappedRecording& r : recordings) {
    const std::string name =
        r.label.empty() ? stem + ".csv" : stem + "-" + file_safe_label(r.label) + ".csv";
    const std::string path = (std::filesystem::path(o.out) / name).string();
    const RateGroup& g = r.recording.groups.front();
    write_rate_group_csv(path, g, r.recording.metadata, units_of(m, g));
    fmt::print("{}: {} rows at {:g} Hz ({:.6g} s) from lines {}-{}{}\n", path, g.size(),
               g.sample_rate_hz(), g.duration_s(), r.first_line, r.last_line,
               r.resampled ? ", resampled" : "");
    written.push_back({{"file", path},
                       {"segment", r.label},
                       {"rows", g.size()},
                       {"sample_rate_hz", g.sample_rate_hz()},
                       {"duration_s", g.duration_s()},
                       {"source_lines", {r.first_line, r.last_line}},
                       {"resampled", r.resampled}});
  }
  if (!o.json.empty())
    write_json(o.json, {{"source", o.data}, {"recordings", written}, {"notices", notices}});
}

}  // namespace

void add_import(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import",
      "read a logger's CSV or MAT-file through a column mapping and write emadiag recordings "
      "(doc/your-data.md)");
  static ImportOptions o;
  cmd->add_option("--data", o.data,
                  "the CSV (any columns; BOM, quotes, CRLF, ';' or tab) or MAT-file (matrices, "
                  "structs or vectors of columns) to read")
      ->required();
  cmd->add_option("--map", o.map,
                  "column mapping TOML (doc/your-data.md); options below add to it");
  cmd->add_option("--column", o.columns,
                  "CHANNEL_UNIT=EXPRESSION, e.g. position_mm='set_point - position_error'");
  cmd->add_option("--constant", o.constants, "CHANNEL_UNIT=NUMBER, e.g. load_kgf=20");
  cmd->add_option("--time", o.time,
                  "the stamps' column and unit, COLUMN[:s|ms|us] (default time_s)");
  cmd->add_option("--segment-by", o.segment_by,
                  "a new recording wherever this column's value changes");
  cmd->add_option("--select", o.select, "COLUMN=VALUE: keep only the rows whose cell reads so");
  cmd->add_option("--metadata-column", o.metadata,
                  "a column whose value in a segment's first row becomes its metadata");
  cmd->add_option("--from", o.from_s, "keep each segment from this many seconds after its start");
  cmd->add_option("--to", o.to_s, "keep each segment up to this many seconds after its start");
  cmd->add_option("--max-time-jitter", o.max_time_jitter,
                  "fraction of a period a stamp may sit off a uniform grid (default 0.01)");
  cmd->add_option("--velocity-from", o.velocity_from,
                  "derive the motor speed from position or position_cmd (needs --lead-mm); "
                  "stated in the metadata, and backlash then cannot show");
  cmd->add_option("--lead-mm", o.lead_mm, "the screw's lead, for --velocity-from");
  cmd->add_flag("--resample", o.resample,
                "interpolate a non-uniform clock onto a uniform one instead of refusing it");
  cmd->add_option("--out", o.out, "directory for the recordings (one CSV per segment)")->required();
  cmd->add_option("--json", o.json, "write what was written as JSON");
  cmd->callback([]() { run_import(o); });
}

}  // namespace emadiag::cli
