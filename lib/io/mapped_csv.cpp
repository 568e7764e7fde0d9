#include "lib/io/mapped_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include "lib/channels.h"
#include "lib/error.h"
#include "lib/io/csv_fields.h"
#include "lib/io/input_file.h"
#include "lib/io/recording_mat.h"
#include "lib/io/sample_clock.h"
#include "lib/numerics/central_difference.h"
#include "lib/parse_number.h"

namespace emadiag {
namespace {

constexpr std::size_t kClockRows = 256;  // the first rows of a segment set its reference period

// The source file's rows of one segment: stamps, the numeric columns the channels read, the
// metadata columns' first values.
struct Segment {
  std::string key;
  std::vector<double> time;
  std::vector<double> resolution;            // of each stamp's text
  std::vector<std::vector<double>> numeric;  // per numeric source column
  std::vector<long> lines;
  std::vector<std::string> metadata_values;
};

struct Layout {
  std::vector<std::string> header;
  std::size_t time = 0;
  std::vector<std::size_t> numeric;                   // file column of each numeric source
  std::vector<std::string> numeric_names;             // time first
  std::vector<std::vector<std::size_t>> term_source;  // per channel, per term: index in numeric
  std::optional<std::size_t> segment_by;
  std::vector<std::size_t> select, metadata;
};

std::size_t column_index(const std::vector<std::string>& header, const std::string& name,
                         const std::string& path, long line, const ColumnMapping& m) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it != header.end()) return static_cast<std::size_t>(it - header.begin());
  std::string have;
  for (const std::string& h : header) have += (have.empty() ? "'" : ", '") + h + "'";
  throw InputError(
      located(path, line, name,
              fmt::format("no such column, which {} reads; the file has {}", m.source, have)));
}

Layout layout_of(const std::vector<std::string>& header, const ColumnMapping& m,
                 const std::string& path, long line) {
  Layout l;
  l.header = header;
  auto numeric_slot = [&](const std::string& name) {
    const auto it = std::find(l.numeric_names.begin(), l.numeric_names.end(), name);
    if (it != l.numeric_names.end()) return static_cast<std::size_t>(it - l.numeric_names.begin());
    l.numeric.push_back(column_index(header, name, path, line, m));
    l.numeric_names.push_back(name);
    return l.numeric.size() - 1;
  };
  l.time = numeric_slot(m.time_column);
  for (const MappedChannel& c : m.channels) {
    std::vector<std::size_t> slots;
    for (const LinearTerm& t : c.terms) slots.push_back(numeric_slot(t.column));
    l.term_source.push_back(std::move(slots));
  }
  if (!m.segment_by.empty()) l.segment_by = column_index(header, m.segment_by, path, line, m);
  for (const RowSelector& s : m.select)
    l.select.push_back(column_index(header, s.column, path, line, m));
  for (const std::string& c : m.metadata_columns)
    l.metadata.push_back(column_index(header, c, path, line, m));
  return l;
}

// Linear interpolation of `y` sampled at `t` onto t0 + k T.
std::vector<double> resampled(const std::vector<double>& t, const std::vector<double>& y,
                              double period, std::size_t n) {
  std::vector<double> out(n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = t.front() + static_cast<double>(k) * period;
    while (j + 2 < t.size() && t[j + 1] <= tk) ++j;
    const double a = std::clamp((tk - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
    out[k] = y[j] + a * (y[j + 1] - y[j]);
  }
  return out;
}

class SegmentBuilder {
 public:
  SegmentBuilder(const std::string& path, const ColumnMapping& m, const Layout& layout,
                 const Metadata& file_metadata, std::vector<std::string>& notices)
      : path_(path), m_(m), layout_(layout), file_metadata_(file_metadata), notices_(notices) {}

  std::optional<MappedRecording> build(Segment s) const {
    const std::string label = m_.segment_by.empty() ? "" : m_.segment_by + "=" + s.key;
    const std::string name = label.empty() ? path_ : fmt::format("{} ({})", path_, label);
    for (double& t : s.time) t *= m_.seconds_per_time_unit;
    keep_window(s);
    if (s.time.size() < 2) {
      notices_.push_back(fmt::format("{}: fewer than two rows (after from_s/to_s); skipped", name));
      return std::nullopt;
    }
    check_increasing(s);
    const std::size_t n_clock = std::min(kClockRows, s.time.size());
    const double resolution =
        common_resolution_s(std::span(s.resolution).first(n_clock)) * m_.seconds_per_time_unit;
    const SampleClock clock(std::span(s.time).first(n_clock), resolution, m_.max_time_jitter);
    MappedRecording out;
    out.label = label;
    out.first_line = s.lines.front();
    out.last_line = s.lines.back();
    double rate = clock.sample_rate_over(s.time.front(), s.time.back(), s.time.size());
    std::size_t n = s.time.size();
    for (std::size_t k = 1; k < s.time.size(); ++k) {
      const auto why = clock.reject_step(s.time[k - 1], s.time[k]);
      if (!why) continue;
      if (!m_.resample)
        throw InputError(located(path_, s.lines[k], m_.time_column,
                                 *why + "; or set [sampling] resample = true"));
      out.resampled = true;
      // The span's mean step, not the median: over many irregular steps the median's error
      // would shift the grid by up to a sample. The stamps being off by up to the largest step
      // deviation seen, the mean step is known to twice that over the span.
      const double steps = static_cast<double>(s.time.size() - 1);
      const double mean_step = (s.time.back() - s.time.front()) / steps;
      double largest = 0.0;
      for (std::size_t j = 1; j < s.time.size(); ++j)
        largest = std::max(largest, std::abs(s.time[j] - s.time[j - 1] - mean_step));
      rate = snapped_sample_rate_hz(mean_step, 2.0 * largest / steps);
      n = static_cast<std::size_t>(std::floor((s.time.back() - s.time.front()) * rate + 1e-9)) + 1;
      notices_.push_back(fmt::format(
          "{}: time stamps not uniform (first at line {}: {}); resampled linearly onto {:g} Hz, "
          "{} rows for {}",
          name, s.lines[k], *why, rate, n, s.time.size()));
      break;
    }
    RateGroup group(rate, s.time.front());
    for (std::size_t c = 0; c < m_.channels.size(); ++c)
      group.add(Channel{m_.channels[c].channel,
                        std::string(si_unit(m_.channels[c].unit.dimension).suffix),
                        channel_values(s, c, out.resampled, 1.0 / rate, n)});
    for (const ConstantChannel& c : m_.constants)
      group.add(Channel{c.channel, std::string(si_unit(c.unit.dimension).suffix),
                        std::vector<double>(n, to_si(c.unit, c.value))});
    if (!m_.velocity_from.empty()) add_derived_velocity(group);
    out.recording.groups.push_back(std::move(group));
    Metadata& md = out.recording.metadata;
    for (const auto& [k, v] : file_metadata_.entries()) md.set(k, v);
    md.set("source", path_);
    if (!label.empty()) md.set("segment", label);
    md.set("source_lines", fmt::format("{}-{}", out.first_line, out.last_line));
    for (std::size_t k = 0; k < m_.metadata_columns.size(); ++k)
      md.set(m_.metadata_columns[k], s.metadata_values[k]);
    if (!m_.velocity_from.empty())
      md.set("velocity_derived_from",
             fmt::format("{}, lead {:g} mm", m_.velocity_from, m_.lead_m * 1e3));
    return out;
  }

 private:
  // The motor speed from the rod: omega = 2 pi (dx/dt) / lead, central differences (one-sided at
  // the ends).
  void add_derived_velocity(RateGroup& group) const {
    if (!group.has(m_.velocity_from))
      throw InputError(fmt::format("{}: the velocity is derived from {}, which {} does not map",
                                   path_, m_.velocity_from, m_.source));
    std::vector<double> w =
        central_difference(group.channel(m_.velocity_from).samples, group.sample_rate_hz());
    for (double& v : w) v *= 2.0 * std::numbers::pi / m_.lead_m;
    group.add(Channel{"velocity", "rad_s", std::move(w)});
  }

  void keep_window(Segment& s) const {
    if (!m_.from_s && !m_.to_s) return;
    const double t0 = s.time.empty() ? 0.0 : s.time.front();
    std::size_t w = 0;
    for (std::size_t k = 0; k < s.time.size(); ++k) {
      const double rel = s.time[k] - t0;
      if ((m_.from_s && rel < *m_.from_s) || (m_.to_s && rel > *m_.to_s)) continue;
      s.time[w] = s.time[k];
      s.resolution[w] = s.resolution[k];
      s.lines[w] = s.lines[k];
      for (auto& col : s.numeric) col[w] = col[k];
      ++w;
    }
    s.time.resize(w);
    s.resolution.resize(w);
    s.lines.resize(w);
    for (auto& col : s.numeric) col.resize(w);
  }

  void check_increasing(const Segment& s) const {
    for (std::size_t k = 1; k < s.time.size(); ++k) {
      if (s.time[k] > s.time[k - 1]) continue;
      const std::string hint =
          m_.segment_by.empty()
              ? "; a file holding many cycles, each with its own clock, is split by a column "
                "that numbers them ([segments] by = \"...\", or --segment-by)"
              : "";
      throw InputError(located(path_, s.lines[k], m_.time_column,
                               fmt::format("time must increase strictly ({:g} s after {:g} s){}",
                                           s.time[k], s.time[k - 1], hint)));
    }
  }

  std::vector<double> channel_values(const Segment& s, std::size_t c, bool resample, double period,
                                     std::size_t n) const {
    const MappedChannel& mc = m_.channels[c];
    std::vector<double> v(s.time.size(), 0.0);
    for (std::size_t t = 0; t < mc.terms.size(); ++t) {
      const std::vector<double>& col = s.numeric[layout_.term_source[c][t]];
      for (std::size_t k = 0; k < v.size(); ++k) v[k] += mc.terms[t].coefficient * col[k];
    }
    for (std::size_t k = 0; k < v.size(); ++k) {
      v[k] = to_si(mc.unit, v[k]);
      if (const std::optional<std::string> why = implausible_reading(mc.unit.dimension, v[k]))
        throw InputError(located(path_, s.lines[k], mc.expression,
                                 fmt::format("{} ({}): {}", mc.channel, mc.unit.suffix, *why)));
    }
    return resample ? resampled(s.time, v, period, n) : v;
  }

  const std::string& path_;
  const ColumnMapping& m_;
  const Layout& layout_;
  const Metadata& file_metadata_;
  std::vector<std::string>& notices_;
};

}  // namespace

std::string file_safe_label(const std::string& label) {
  std::string out;
  for (char c : label)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  return out;
}

namespace {

// A mapping that names nothing, or that both maps the velocity and derives it.
void check_mapping(const ColumnMapping& m) {
  if (m.channels.empty() && m.constants.empty())
    throw InputError(fmt::format("{}: names no channel ([channels] or --column)", m.source));
  if (!m.velocity_from.empty())
    for (const MappedChannel& c : m.channels)
      if (c.channel == "velocity")
        throw InputError(
            fmt::format("{}: velocity is both mapped ('{}') and derived from {}; keep one",
                        m.source, c.expression, m.velocity_from));
}

// What precedes the rows: the `# key: value` metadata, the header's layout and its separator.
struct MappedHeader {
  Metadata metadata;
  Layout layout;
  char separator = ',';
};

// Reads up to and including the header row; line_number counts the lines read.
MappedHeader read_mapped_header(std::istream& in, const std::string& path, const ColumnMapping& m,
                                long& line_number) {
  Metadata metadata;
  std::string line;
  std::vector<std::string_view> fields;
  while (std::getline(in, line)) {
    ++line_number;
    check_csv_line_length(path, line_number, line.size());
    const std::string_view text =
        trim_csv_blank(line_number == 1 ? without_byte_order_mark(line) : std::string_view(line));
    if (text.empty()) continue;
    if (text.front() == '#') {
      const auto [key, value] = metadata_entry(text.substr(1));
      metadata.set(key, value);
      continue;
    }
    const char separator = detect_csv_separator(text);
    if (!split_csv_fields(text, separator, fields))
      throw InputError(located(path, line_number, "", "a quoted column name is not closed"));
    return {std::move(metadata),
            layout_of(std::vector<std::string>(fields.begin(), fields.end()), m, path, line_number),
            separator};
  }
  throw InputError(fmt::format("{}: no header row", path));
}

// One row's numeric cells appended to its segment (the time column's resolution too).
void append_row(Segment& current, const std::vector<std::string_view>& fields, const Layout& layout,
                const std::string& path, long line_number) {
  for (std::size_t k = 0; k < layout.numeric.size(); ++k) {
    const std::string_view f = fields[layout.numeric[k]];
    const std::string& column = layout.numeric_names[k];
    if (f.empty()) throw InputError(located(path, line_number, column, "empty cell"));
    const auto v = parse_whole_number(f);
    if (!v) throw InputError(located(path, line_number, column, why_not_a_number(f)));
    if (!std::isfinite(*v))
      throw InputError(
          located(path, line_number, column,
                  fmt::format("{}: NaN and infinite values are not allowed", cell_excerpt(f))));
    current.numeric[k].push_back(*v);
    if (k == layout.time) {
      current.time.push_back(*v);
      current.resolution.push_back(stamp_resolution_s(f));
    }
  }
  current.lines.push_back(line_number);
}

}  // namespace

namespace {

// A source table's rows as text fields, each with the number a message gives it (the line in a
// file, the row of a matrix). Returns false at the end.
class RowSource {
 public:
  virtual ~RowSource() = default;
  virtual bool next(std::vector<std::string_view>& fields, long& row) = 0;
};

class CsvRows : public RowSource {
 public:
  CsvRows(std::istream& in, const std::string& path, char separator, long& line_number)
      : in_(in), path_(path), separator_(separator), line_number_(line_number) {}
  bool next(std::vector<std::string_view>& fields, long& row) override {
    while (std::getline(in_, line_)) {
      ++line_number_;
      check_csv_line_length(path_, line_number_, line_.size());
      if (trim_csv_blank(line_).empty()) continue;
      if (in_.eof()) throw InputError(located(path_, line_number_, "", kUnterminatedLastRow));
      if (!split_csv_fields(line_, separator_, fields))
        throw InputError(located(path_, line_number_, "", "a quoted field is not closed"));
      row = line_number_;
      return true;
    }
    return false;
  }

 private:
  std::istream& in_;
  const std::string& path_;
  char separator_;
  long& line_number_;
  std::string line_;
};

// A table of numbers, each cell as its shortest exact text (so a selector or a segment key
// compares as it would in a CSV, and the values parse back to the same doubles).
class TableRows : public RowSource {
 public:
  explicit TableRows(const MatTable& table) : table_(table), cells_(table.columns.size()) {}
  bool next(std::vector<std::string_view>& fields, long& row) override {
    if (next_ >= table_.rows()) return false;
    fields.resize(cells_.size());
    for (std::size_t c = 0; c < cells_.size(); ++c) {
      cells_[c] = fmt::format("{}", table_.values[c][next_]);
      fields[c] = cells_[c];
    }
    row = static_cast<long>(++next_);
    return true;
  }

 private:
  const MatTable& table_;
  std::vector<std::string> cells_;
  std::size_t next_ = 0;
};

// The rows of one source split into segments and built into recordings.
void read_mapped_rows(RowSource& rows, const std::string& path, const MappedHeader& header,
                      const ColumnMapping& m, std::vector<std::string>& said,
                      std::vector<MappedRecording>& out) {
  const Layout& layout = header.layout;
  const SegmentBuilder builder(path, m, layout, header.metadata, said);
  Segment current;
  bool open = false;
  auto close = [&] {
    if (!open) return;
    if (auto r = builder.build(std::move(current))) out.push_back(std::move(*r));
    current = Segment{};
    open = false;
  };
  std::vector<std::string_view> fields;
  long row = 0;
  while (rows.next(fields, row)) {
    if (fields.size() != layout.header.size())
      throw InputError(located(path, row, "",
                               fmt::format("ragged row: {} fields, the header has {}",
                                           fields.size(), layout.header.size())));
    bool selected = true;
    for (std::size_t k = 0; k < m.select.size(); ++k)
      selected = selected && fields[layout.select[k]] == m.select[k].value;
    if (!selected) continue;
    const std::string key = layout.segment_by ? std::string(fields[*layout.segment_by]) : "";
    if (open && key != current.key) close();
    if (!open) {
      open = true;
      current.key = key;
      current.numeric.resize(layout.numeric.size());
      for (std::size_t c : layout.metadata) current.metadata_values.emplace_back(fields[c]);
    }
    append_row(current, fields, layout, path, row);
  }
  close();
}

}  // namespace

std::vector<MappedRecording> read_mapped_csv(const std::string& path, const ColumnMapping& m,
                                             std::vector<std::string>* notices) {
  check_mapping(m);
  check_input_file(path, "recording");
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the file for reading", path));
  std::vector<std::string> local_notices;
  std::vector<std::string>& said = notices ? *notices : local_notices;
  long line_number = 0;
  const MappedHeader header = read_mapped_header(in, path, m, line_number);
  CsvRows rows(in, path, header.separator, line_number);
  std::vector<MappedRecording> out;
  read_mapped_rows(rows, path, header, m, said, out);
  if (out.empty())
    throw InputError(fmt::format("{}: no rows{} ({} lines read)", path,
                                 m.select.empty() ? "" : " pass the row selectors", line_number));
  return out;
}

std::vector<MappedRecording> read_mapped_mat(const std::string& path, const ColumnMapping& m,
                                             std::vector<std::string>* notices) {
  check_mapping(m);
  std::vector<std::string> local_notices;
  std::vector<std::string>& said = notices ? *notices : local_notices;
  Metadata file_metadata;
  std::vector<MatTable> tables = read_mat_tables(path, m.matrix_columns, &file_metadata);
  std::vector<MappedRecording> out;
  for (MatTable& table : tables) {
    const std::string where =
        table.name.empty() ? path : fmt::format("{}, variable '{}'", path, table.name);
    if (m.rate_hz && std::find(table.columns.begin(), table.columns.end(), m.time_column) ==
                         table.columns.end()) {
      // A matrix without stamps: row k (0-based) at k / rate_hz, in the mapping's time unit.
      std::vector<double> t(table.rows());
      for (std::size_t k = 0; k < t.size(); ++k)
        t[k] = static_cast<double>(k) / *m.rate_hz / m.seconds_per_time_unit;
      table.columns.push_back(m.time_column);
      table.values.push_back(std::move(t));
    }
    MappedHeader header{file_metadata, layout_of(table.columns, m, where, 0), ','};
    if (!table.name.empty()) header.metadata.set("variable", table.name);
    TableRows rows(table);
    const std::size_t before = out.size();
    read_mapped_rows(rows, where, header, m, said, out);
    // Each matrix is a recording of its own: its name labels it when no column splits it.
    if (m.segment_by.empty() && !table.name.empty() && tables.size() > 1)
      for (std::size_t k = before; k < out.size(); ++k) out[k].label = "variable=" + table.name;
  }
  if (out.empty())
    throw InputError(
        fmt::format("{}: no rows{}", path, m.select.empty() ? "" : " pass the row selectors"));
  return out;
}

}  // namespace emadiag
