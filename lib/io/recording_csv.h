#pragma once
// Recording CSV (doc/datasets.md): one file per rate group.
//
//   # scenario: sine-spring-low-ball_jam      <- metadata, `# key: value`, kept and passed through
//   time_s,position_m,temp_nut_F,...           <- header; every channel `<quantity>_<unit>`
//   0,0.001,80.2,...
//
// Reading converts every unit suffix to SI, checks that time is strictly increasing and uniform
// (lib/io/sample_clock.h: each step within 2 max_time_jitter of the sample period, plus the
// stamps' written resolution), and rejects empty cells, NaN/inf, text in a numeric column, a
// temperature below absolute zero and ragged rows with an InputError naming file, row (the line
// number in the file) and column. A column whose quantity emadiag does not know is ignored with
// one notice; a canonical quantity with a unit of the wrong dimension is an error. What
// spreadsheets and loggers add is tolerated (lib/io/csv_fields.h): a UTF-8 byte-order mark,
// quoted fields, CRLF line ends, ';' or tab separators. A metadata line named as a canonical
// channel the columns lack (`# load_N: 392`) makes that channel a constant, with a notice.
//
// RecordingCsvReader streams: memory is one chunk, however long the file. RecordingCsvWriter
// streams too and writes to a temporary file renamed into place on commit(), so an interrupted or
// failed write never leaves a half file under the final name.
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "lib/io/part_files.h"
#include "lib/io/sample_clock.h"
#include "lib/recording.h"
#include "lib/units.h"

namespace emadiag {

struct CsvReadOptions {
  /// How far, as a fraction of the sample period, a stamp may sit off a uniform grid: each step
  /// may differ from the period by twice this, plus the stamps' written resolution
  /// (lib/io/sample_clock.h). Default 0.01.
  double max_time_jitter = 0.01;
  /// Refuse a reading no actuator gives (lib/channels.h implausible_reading: 1e308 N, a
  /// temperature below absolute zero) with its row and column. Default on; off reads numbers of
  /// any magnitude (the number codec's own tests).
  bool refuse_implausible = true;
};

/// Rows of a chunk, column-major: time and one vector per channel, values in SI.
struct CsvChunk {
  std::vector<double> time_s;
  std::vector<std::vector<double>> columns;
};

class RecordingCsvReader {
 public:
  /// Opens the file and reads metadata, header and the first two rows (to know the sample rate).
  explicit RecordingCsvReader(const std::string& path, CsvReadOptions options = {});

  const std::string& path() const { return path_; }
  const Metadata& metadata() const { return metadata_; }
  /// Channel names (no unit suffix) and their SI units, in file order, ignored columns left out.
  const std::vector<std::string>& channel_names() const { return names_; }
  const std::vector<std::string>& channel_units() const { return si_units_; }
  /// The units as written in the file (before conversion).
  const std::vector<Unit>& file_units() const { return file_units_; }
  const std::vector<std::string>& notices() const { return notices_; }
  /// The rate over the rows read ahead (up to 256), snapped to a whole number of hertz when
  /// within the estimate's uncertainty (lib/io/sample_clock.h).
  double sample_rate_hz() const { return sample_rate_hz_; }
  /// The rate over a whole span of `rows` stamps, snapped the same way.
  double sample_rate_over(double first, double last, std::size_t rows) const;
  double start_time_s() const { return start_time_s_; }

  /// Reads up to max_rows rows into chunk (cleared first). Returns the number read, 0 at the end.
  std::size_t read(std::size_t max_rows, CsvChunk& chunk);

 private:
  bool parse_next_row(std::vector<double>& values);
  void parse_header(const std::string& line);
  void check_time(double t);
  void add_metadata_constants();

  std::string path_;
  CsvReadOptions options_;
  std::ifstream in_;
  long line_number_ = 0;
  std::string line_;
  char separator_ = ',';
  Metadata metadata_;
  std::vector<long> metadata_lines_;                       // the line of each metadata entry
  std::vector<std::pair<std::size_t, double>> constants_;  // channel slot, SI value
  std::optional<SampleClock> clock_;                       // set once the first rows are read
  std::string_view time_text_;                             // the last row's time cell
  std::vector<std::string> names_, si_units_, notices_;
  std::vector<Unit> file_units_;
  std::vector<int> column_slot_;  // per file column: -1 ignored, -2 time, else channel index
  std::vector<std::string> header_;
  std::vector<std::vector<double>> pending_;  // rows read ahead by the constructor
  double sample_rate_hz_ = 0.0, start_time_s_ = 0.0;
  double last_time_ = 0.0;
  long rows_seen_ = 0;
};

/// Reads a whole file into a RateGroup (metadata copied into *metadata when given).
RateGroup read_rate_group_csv(const std::string& path, Metadata* metadata = nullptr,
                              std::vector<std::string>* notices = nullptr,
                              CsvReadOptions options = {});
/// Reads one or more files of the same run into a Recording; metadata from all, first wins.
Recording read_recording_csv(const std::vector<std::string>& paths,
                             std::vector<std::string>* notices = nullptr,
                             CsvReadOptions options = {});

struct CsvWriteOptions {
  /// Significant digits of channel values; 0 (default) writes the shortest text that reads back
  /// to the identical double, so a round trip is exact.
  int significant_digits = 0;
  /// Decimals of time_s; -1 (default) picks ceil(log10(rate) + 6.5): rounding then moves a step by
  /// at most 3.2e-7 of the sample period, inside the reader's 1e-6.
  int time_decimals = -1;
  /// Fixed decimals per channel (in the unit written), for producers that know their sensors'
  /// resolution; -1 or a missing entry falls back to significant_digits. Fixed output of a value
  /// under 1e9 is formatted by integer arithmetic, several times faster than general formatting.
  std::vector<int> decimals;
  /// Column names carry the unit suffix (`load_N`); false for tables whose columns are
  /// dimensionless (normalized residuals), named as given.
  bool unit_suffix = true;
};

class RecordingCsvWriter {
 public:
  /// `units[k]` is the unit channel k is written in (values are given in SI and converted).
  RecordingCsvWriter(const std::string& path, const Metadata& metadata,
                     const std::vector<std::string>& names, const std::vector<Unit>& units,
                     double sample_rate_hz, double start_time_s, CsvWriteOptions options = {});
  ~RecordingCsvWriter();
  RecordingCsvWriter(const RecordingCsvWriter&) = delete;
  RecordingCsvWriter& operator=(const RecordingCsvWriter&) = delete;

  /// Appends rows; columns[k] holds channel k's SI values, all of one length.
  void write(const std::vector<std::span<const double>>& columns);
  /// Flushes and renames the temporary file into place. Without it, nothing appears at `path`.
  void commit();
  std::size_t rows_written() const { return rows_; }

 private:
  void flush_buffer();
  std::string path_, temp_path_;
  PartFileRegistration removed_on_a_signal_;
  std::FILE* file_ = nullptr;
  std::vector<Unit> units_;
  double sample_rate_hz_, start_time_s_;
  CsvWriteOptions options_;
  int time_decimals_;
  std::size_t rows_ = 0;
  std::string buffer_, line_;
};

/// Writes a whole RateGroup; `units` per channel (empty = SI for all).
void write_rate_group_csv(const std::string& path, const RateGroup& group, const Metadata& metadata,
                          const std::vector<Unit>& units = {}, CsvWriteOptions options = {});

}  // namespace emadiag
