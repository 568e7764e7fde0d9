#include "lib/io/recording_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <unordered_set>

#include "lib/channels.h"
#include "lib/error.h"
#include "lib/io/csv_fields.h"
#include "lib/io/input_file.h"
#include "lib/io/recording_column.h"
#include "lib/parse_number.h"

namespace emadiag {
namespace {

// Ignored columns named one notice each, up to this many; the rest are counted in one.
constexpr std::size_t kIgnoredColumnNotices = 20;

std::string_view trim(std::string_view s) {
  return trim_csv_blank(s);
}

// Rows read ahead before the first chunk: the sample period is their median step.
constexpr std::size_t kReadAheadRows = 256;

// Longest text one value can take (general format of a double, or a fixed one up to 1e9).
constexpr std::size_t kMaxValueChars = 40;

// Writes v with `decimals` fixed decimals at p, trailing zeros dropped (one kept after the point);
// returns the end. Values under ~9e15 after scaling go through integer arithmetic: the fraction's
// digits are written in place from the right, two at a time.
char* write_fixed(char* p, double v, int decimals) {
  static constexpr double kPow10[] = {1,   1e1, 1e2, 1e3,  1e4,  1e5, 1e6,
                                      1e7, 1e8, 1e9, 1e10, 1e11, 1e12};
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  if (decimals < 0 || decimals > 12 || !(std::abs(v) * kPow10[decimals] < 9e15))
    return std::to_chars(p, p + kMaxValueChars, v, std::chars_format::general, 17).ptr;
  const double scaled = v * kPow10[decimals];
  auto q = static_cast<long long>(scaled < 0 ? scaled - 0.5 : scaled + 0.5);
  if (q < 0) {
    *p++ = '-';
    q = -q;
  }
  const auto scale = static_cast<unsigned long long>(kPow10[decimals]);
  const auto uq = static_cast<unsigned long long>(q);
  p = std::to_chars(p, p + kMaxValueChars, uq / scale).ptr;
  if (decimals == 0) return p;
  *p++ = '.';
  unsigned long long fraction = uq % scale;
  char* const end = p + decimals;
  char* w = end;
  for (int k = decimals; k >= 2; k -= 2) {
    const auto pair = static_cast<std::size_t>(fraction % 100) * 2;
    fraction /= 100;
    w -= 2;
    w[0] = kPairs[pair];
    w[1] = kPairs[pair + 1];
  }
  if (w > p) *--w = static_cast<char>('0' + fraction);
  char* last = end;
  while (last > p + 1 && last[-1] == '0') --last;
  return last;
}

}  // namespace

RecordingCsvReader::RecordingCsvReader(const std::string& path, CsvReadOptions options)
    : path_((check_input_file(path, "recording"), path)), options_(options), in_(path) {
  if (!in_) throw InputError(fmt::format("{}: cannot open the file for reading", path));
  bool have_header = false;
  while (std::getline(in_, line_)) {
    ++line_number_;
    check_csv_line_length(path_, line_number_, line_.size());
    const std::string_view text =
        trim(line_number_ == 1 ? without_byte_order_mark(line_) : std::string_view(line_));
    if (text.empty()) continue;
    if (text.front() == '#') {
      const auto [key, value] = metadata_entry(text.substr(1));
      if (!metadata_.find(key)) metadata_lines_.push_back(line_number_);  // its first line
      metadata_.set(key, value);
      continue;
    }
    separator_ = detect_csv_separator(text);
    parse_header(std::string(text));
    have_header = true;
    break;
  }
  if (!have_header)
    throw InputError(fmt::format("{}: no header row (expected a line starting with time_s)", path));
  add_metadata_constants();
  std::vector<double> stamps;
  std::vector<long> lines;
  std::vector<double> resolutions;
  for (std::size_t k = 0; k < kReadAheadRows; ++k) {
    std::vector<double> row;
    if (!parse_next_row(row)) break;
    stamps.push_back(row[0]);
    lines.push_back(line_number_);
    resolutions.push_back(stamp_resolution_s(time_text_));
    pending_.push_back(std::move(row));
  }
  if (pending_.size() < 2)
    throw InputError(
        fmt::format("{}: fewer than two data rows; a sample rate cannot be known", path));
  clock_.emplace(stamps, common_resolution_s(resolutions), options_.max_time_jitter);
  sample_rate_hz_ = clock_->sample_rate_hz();
  // stamps of -1e308 and 1e308 (a period of inf) or steps of 1e-310 s (a rate of inf)
  if (!(std::isfinite(sample_rate_hz_) && sample_rate_hz_ > 0.0))
    throw InputError(located(
        path_, lines[1], "time_s",
        fmt::format("the time stamps give a sample rate of {:g} Hz (steps of {:g} s): the time "
                    "column must rise by a finite, positive step in seconds",
                    sample_rate_hz_, stamps[1] - stamps[0])));
  for (std::size_t k = 1; k < stamps.size(); ++k)
    if (const auto why = clock_->reject_step(stamps[k - 1], stamps[k]))
      throw InputError(located(path_, lines[k], "time_s", *why));
}

double RecordingCsvReader::sample_rate_over(double first, double last, std::size_t rows) const {
  return clock_->sample_rate_over(first, last, rows);
}

// `# load_N: 392`: a channel the columns lack, constant at that value (a load cell's set point,
// a room's temperature), converted like a column of that name.
void RecordingCsvReader::add_metadata_constants() {
  std::size_t line = 0;
  for (const auto& [key, value] : metadata_.entries()) {
    const long at = metadata_lines_[line++];
    const auto parsed = parse_column_name(key);
    if (!parsed) continue;
    const auto spec = find_canonical_channel(parsed->quantity);
    if (!spec || spec->dimension != parsed->unit.dimension) continue;
    if (std::find(names_.begin(), names_.end(), parsed->quantity) != names_.end()) continue;
    const std::optional<double> v = parse_whole_number(value);
    if (!v || !std::isfinite(*v))
      throw InputError(located(path_, at, key,
                               fmt::format("'{}': a metadata line named as a channel sets that "
                                           "channel to a constant and must hold a number",
                                           value)));
    const double si = to_si(parsed->unit, *v);
    notices_.push_back(
        located(path_, at, key,
                fmt::format("{} is not a column: held constant at {:g} {} from this metadata line",
                            parsed->quantity, si, si_unit(parsed->unit.dimension).suffix)));
    constants_.push_back({names_.size(), si});
    names_.push_back(parsed->quantity);
    si_units_.emplace_back(si_unit(parsed->unit.dimension).suffix);
    file_units_.push_back(parsed->unit);
  }
}

void RecordingCsvReader::parse_header(const std::string& line) {
  std::vector<std::string_view> fields;
  if (!split_csv_fields(line, separator_, fields))
    throw InputError(located(path_, line_number_, "", "a quoted column name is not closed"));
  bool have_time = false;
  std::unordered_set<std::string_view> seen;  // views into `line`
  std::size_t ignored = 0;
  const auto ignore = [&](const std::string& column, const std::string& why) {
    if (++ignored <= kIgnoredColumnNotices)
      notices_.push_back(located(path_, line_number_, column, why));
    column_slot_.push_back(-1);
  };
  for (std::string_view f : fields) {
    const std::string column(f);
    if (!seen.insert(f).second)
      throw InputError(located(path_, line_number_, column, "duplicate column in the header"));
    header_.push_back(column);
    const RecordingColumn role = classify_recording_column(column);
    switch (role.kind) {
      case RecordingColumn::Kind::kTime:
        have_time = true;
        column_slot_.push_back(-2);
        continue;
      case RecordingColumn::Kind::kInvalid:
        throw InputError(located(path_, line_number_, column, role.message));
      case RecordingColumn::Kind::kIgnored:
        ignore(column, role.message);
        continue;
      case RecordingColumn::Kind::kChannel:
        break;
    }
    for (const std::string& n : names_)
      if (n == role.quantity)
        throw InputError(located(path_, line_number_, column,
                                 "channel '" + n + "' appears twice (in different units)"));
    column_slot_.push_back(static_cast<int>(names_.size()));
    names_.push_back(role.quantity);
    si_units_.emplace_back(si_unit(role.unit.dimension).suffix);
    file_units_.push_back(role.unit);
  }
  if (ignored > kIgnoredColumnNotices)
    notices_.push_back(
        located(path_, line_number_, "",
                fmt::format("{} more columns ignored (the first {} are named above)",
                            ignored - kIgnoredColumnNotices, kIgnoredColumnNotices)));
  if (!have_time)
    throw InputError(located(path_, line_number_, "time_s", "the required time column is missing"));
}

bool RecordingCsvReader::parse_next_row(std::vector<double>& values) {
  static thread_local std::vector<std::string_view> fields;
  for (;;) {
    if (!std::getline(in_, line_)) return false;
    ++line_number_;
    check_csv_line_length(path_, line_number_, line_.size());
    if (!trim(line_).empty()) break;
  }
  if (in_.eof()) throw InputError(located(path_, line_number_, "", kUnterminatedLastRow));
  if (!split_csv_fields(line_, separator_, fields))
    throw InputError(located(path_, line_number_, "", "a quoted field is not closed"));
  if (fields.size() != header_.size())
    throw InputError(located(
        path_, line_number_, "",
        fmt::format("ragged row: {} fields, the header has {}", fields.size(), header_.size())));
  values.assign(names_.size() + 1, 0.0);
  for (std::size_t c = 0; c < fields.size(); ++c) {
    const int slot = column_slot_[c];
    if (slot == -1) continue;
    const std::string_view f = fields[c];
    if (f.empty()) throw InputError(located(path_, line_number_, header_[c], "empty cell"));
    const std::optional<double> parsed = parse_whole_number(f);
    if (!parsed) throw InputError(located(path_, line_number_, header_[c], why_not_a_number(f)));
    const double v = *parsed;
    if (!std::isfinite(v))
      throw InputError(
          located(path_, line_number_, header_[c],
                  fmt::format("{}: NaN and infinite values are not allowed", cell_excerpt(f))));
    if (slot == -2) {
      time_text_ = f;
      check_time(v);
      values[0] = v;
    } else {
      const Unit& unit = file_units_[static_cast<std::size_t>(slot)];
      const double si = to_si(unit, v);
      if (const std::optional<std::string> why =
              options_.refuse_implausible ? implausible_reading(unit.dimension, si) : std::nullopt)
        throw InputError(
            located(path_, line_number_, header_[c], fmt::format("{}: {}", cell_excerpt(f), *why)));
      values[static_cast<std::size_t>(slot) + 1] = si;
    }
  }
  for (const auto& [slot, si] : constants_) values[slot + 1] = si;
  ++rows_seen_;
  return true;
}

void RecordingCsvReader::check_time(double t) {
  if (rows_seen_ == 0) {
    start_time_s_ = t;
  } else {
    if (t <= last_time_)
      throw InputError(
          located(path_, line_number_, "time_s",
                  fmt::format("time must increase strictly ({} after {})", t, last_time_)));
    // The rows read ahead are checked once the clock is set from them.
    if (clock_)
      if (const auto why = clock_->reject_step(last_time_, t))
        throw InputError(located(path_, line_number_, "time_s", *why));
  }
  last_time_ = t;
}

std::size_t RecordingCsvReader::read(std::size_t max_rows, CsvChunk& chunk) {
  chunk.time_s.clear();
  chunk.columns.resize(names_.size());
  for (auto& c : chunk.columns) c.clear();
  std::vector<double> row;
  std::size_t n = 0;
  while (n < max_rows) {
    if (!pending_.empty()) {
      row = std::move(pending_.front());
      pending_.erase(pending_.begin());
    } else if (!parse_next_row(row)) {
      break;
    }
    chunk.time_s.push_back(row[0]);
    for (std::size_t k = 0; k < names_.size(); ++k) chunk.columns[k].push_back(row[k + 1]);
    ++n;
  }
  return n;
}

RateGroup read_rate_group_csv(const std::string& path, Metadata* metadata,
                              std::vector<std::string>* notices, CsvReadOptions options) {
  RecordingCsvReader reader(path, options);
  std::vector<std::vector<double>> columns(reader.channel_names().size());
  double first = 0.0, last = 0.0;
  std::size_t rows = 0;
  CsvChunk chunk;
  while (const std::size_t n = reader.read(65536, chunk)) {
    if (rows == 0) first = chunk.time_s.front();
    last = chunk.time_s.back();
    rows += n;
    for (std::size_t k = 0; k < columns.size(); ++k)
      columns[k].insert(columns[k].end(), chunk.columns[k].begin(), chunk.columns[k].end());
  }
  // The whole span gives the rate to far better than the first step does.
  RateGroup group(reader.sample_rate_over(first, last, rows), first);
  for (std::size_t k = 0; k < columns.size(); ++k)
    group.add(Channel{reader.channel_names()[k], reader.channel_units()[k], std::move(columns[k])});
  if (metadata)
    for (const auto& [k, v] : reader.metadata().entries()) metadata->set(k, v);
  if (notices) notices->insert(notices->end(), reader.notices().begin(), reader.notices().end());
  return group;
}

Recording read_recording_csv(const std::vector<std::string>& paths,
                             std::vector<std::string>* notices, CsvReadOptions options) {
  Recording recording;
  for (const std::string& path : paths) {
    Metadata m;
    recording.groups.push_back(read_rate_group_csv(path, &m, notices, options));
    for (const auto& [k, v] : m.entries())
      if (!recording.metadata.find(k)) recording.metadata.set(k, v);
  }
  return recording;
}

// ---------------------------------------------------------------------------------------------

RecordingCsvWriter::RecordingCsvWriter(const std::string& path, const Metadata& metadata,
                                       const std::vector<std::string>& names,
                                       const std::vector<Unit>& units, double sample_rate_hz,
                                       double start_time_s, CsvWriteOptions options)
    : path_(path),
      temp_path_(path + ".part"),
      removed_on_a_signal_(temp_path_),
      units_(units),
      sample_rate_hz_(sample_rate_hz),
      start_time_s_(start_time_s),
      options_(options) {
  EMADIAG_CHECK(names.size() == units.size(), "one unit per channel");
  EMADIAG_CHECK(sample_rate_hz > 0.0, "sample rate must be positive");
  time_decimals_ = options.time_decimals >= 0
                       ? options.time_decimals
                       : static_cast<int>(std::ceil(std::log10(sample_rate_hz) + 6.5));
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (!file_) throw InputError(fmt::format("{}: cannot open for writing", temp_path_));
  for (const auto& [k, v] : metadata.entries())
    buffer_ += v.empty() ? fmt::format("# {}\n", k) : fmt::format("# {}: {}\n", k, v);
  buffer_ += "time_s";
  for (std::size_t k = 0; k < names.size(); ++k)
    buffer_ +=
        options.unit_suffix ? fmt::format(",{}_{}", names[k], units[k].suffix) : "," + names[k];
  buffer_ += '\n';
}

RecordingCsvWriter::~RecordingCsvWriter() {
  if (file_) {
    std::fclose(file_);
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
  }
}

void RecordingCsvWriter::write(const std::vector<std::span<const double>>& columns) {
  EMADIAG_CHECK(columns.size() == units_.size(), "one column per channel");
  const std::size_t n = columns.empty() ? 0 : columns.front().size();
  for (const auto& c : columns) EMADIAG_CHECK(c.size() == n, "columns of one length");
  line_.resize((columns.size() + 1) * kMaxValueChars + 2);
  for (std::size_t r = 0; r < n; ++r) {
    char* p = line_.data();
    p = write_fixed(p, start_time_s_ + static_cast<double>(rows_ + r) / sample_rate_hz_,
                    time_decimals_);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const double v = units_[k].scale == 1.0 && units_[k].offset == 0.0
                           ? columns[k][r]
                           : from_si(units_[k], columns[k][r]);
      *p++ = ',';
      const int decimals = k < options_.decimals.size() ? options_.decimals[k] : -1;
      if (decimals >= 0)
        p = write_fixed(p, v, decimals);
      else if (options_.significant_digits > 0)
        p = std::to_chars(p, p + kMaxValueChars, v, std::chars_format::general,
                          options_.significant_digits)
                .ptr;
      else
        p = std::to_chars(p, p + kMaxValueChars, v).ptr;
    }
    *p++ = '\n';
    buffer_.append(line_.data(), p);
    if (buffer_.size() > (1u << 20)) flush_buffer();
  }
  rows_ += n;
}

void RecordingCsvWriter::flush_buffer() {
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    throw InputError(fmt::format("{}: write failed: {}", temp_path_, std::strerror(errno)));
  buffer_.clear();
}

void RecordingCsvWriter::commit() {
  EMADIAG_CHECK(file_ != nullptr, "commit() once");
  flush_buffer();
  const bool ok = std::fflush(file_) == 0;
  const int flush_errno = errno;
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(temp_path_, ec);
    throw InputError(fmt::format("{}: write failed: {}", temp_path_, std::strerror(flush_errno)));
  }
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp_path_, ignored);
    throw InputError(fmt::format("{}: cannot rename into place: {}", path_, ec.message()));
  }
  removed_on_a_signal_.release();
}

void write_rate_group_csv(const std::string& path, const RateGroup& group, const Metadata& metadata,
                          const std::vector<Unit>& units, CsvWriteOptions options) {
  std::vector<std::string> names;
  std::vector<Unit> out_units = units;
  std::vector<std::span<const double>> columns;
  for (const Channel& c : group.channels()) {
    names.push_back(c.name);
    columns.emplace_back(c.samples);
    if (units.empty()) {
      const auto u = find_unit(c.unit);
      EMADIAG_CHECK(u.has_value(), "channel " + c.name + " has unit " + c.unit);
      out_units.push_back(*u);
    }
  }
  RecordingCsvWriter writer(path, metadata, names, out_units, group.sample_rate_hz(),
                            group.start_time_s(), options);
  writer.write(columns);
  writer.commit();
}

}  // namespace emadiag
