#pragma once
// How a user's CSV or MAT-file becomes emadiag recordings (doc/your-data.md): which source column, or sum of
// columns, is which channel and in which unit; channels held constant; how one file with many
// cycles splits into many recordings; how its time stamps are read.
//
// As a TOML file (`emadiag import --map FILE`), every table optional:
//
//   [time]
//   column = "time"                # the stamps' source column; default "time_s"
//   unit = "s"                     # s, ms or us; default s
//   rate_hz = 25                   # a MAT-file's matrix without a time column: row k at k / rate
//   [channels]                     # <channel>_<unit> = "expression over source columns"
//   position_cmd_mm = "set_point"
//   position_mm = "set_point - position_error"
//   current_A = "current"
//   [constants]                    # <channel>_<unit> = number, for a channel the file lacks
//   load_kgf = 20
//   [segments]
//   by = "group"                   # a new recording wherever this column's value changes
//   select = { load = "20" }       # keep only the rows whose cells read so (as text)
//   metadata = ["load", "run"]     # columns whose value (first row) becomes segment metadata
//   from_s = 0.5                   # within each segment, seconds after its first stamp
//   to_s = 12.0
//   [matrix]                       # a MAT-file's matrices (lib/io/recording_mat.h read_mat_tables)
//   columns = ["set_point", "position_error", "current"]   # the name of each column
//   [sampling]
//   max_time_jitter = 0.01         # lib/io/sample_clock.h
//   resample = false               # true: a non-uniform clock is interpolated onto a uniform one
//   [derived]                      # a channel the file lacks, computed from another
//   velocity_from = "position"     # the motor speed from the rod position (or position_cmd):
//   lead_mm = 5                    #   2 pi dx/dt / lead, central differences; stated in the
//                                  #   metadata (velocity_derived_from), and effects that need a
//                                  #   motor-side angle (backlash) then cannot show
//
// An expression is a sum of terms `[coefficient *] column`, joined by ` + ` or ` - ` (blanks
// around the operator); a column name holding blanks or operators is written in backquotes.
// The same can be given on the command line (add_channel_spec and friends), after the file.
#include <optional>
#include <string>
#include <vector>

#include "lib/units.h"

namespace emadiag {

struct LinearTerm {
  double coefficient = 1.0;
  std::string column;
};

/// A canonical channel computed from source columns, in `unit`, then converted to SI.
struct MappedChannel {
  std::string channel;  ///< canonical name, e.g. "position"
  Unit unit;
  std::vector<LinearTerm> terms;
  std::string expression;  ///< as written, for messages
};

struct ConstantChannel {
  std::string channel;
  Unit unit;
  double value = 0.0;  ///< in `unit`
};

struct RowSelector {
  std::string column;
  std::string value;  ///< compared with the cell's text
};

struct ColumnMapping {
  std::string time_column = "time_s";
  double seconds_per_time_unit = 1.0;
  /// Set: a MAT-file's table without the time column has row k at k / rate_hz.
  std::optional<double> rate_hz;
  /// The names of a MAT-file matrix's columns, in order; empty: column1, column2, ...
  std::vector<std::string> matrix_columns;
  std::vector<MappedChannel> channels;
  std::vector<ConstantChannel> constants;
  std::string segment_by;  ///< empty: the whole file is one recording
  std::vector<RowSelector> select;
  std::vector<std::string> metadata_columns;
  std::optional<double> from_s, to_s;
  double max_time_jitter = 0.01;
  bool resample = false;
  /// Empty, or the mapped channel ("position", "position_cmd") the velocity is derived from.
  std::string velocity_from;
  double lead_m = 0.0;  ///< the screw's lead, for velocity_from
  /// Where the mapping came from, for messages ("map.toml", "--column").
  std::string source = "the column mapping";
};

/// Reads a mapping TOML; an InputError names the file, line and key of anything wrong.
ColumnMapping read_column_mapping(const std::string& path);

/// `position_mm=set_point - position_error`: adds or replaces a channel. `where` names the option.
void add_channel_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where);
/// `load_N=392`: adds or replaces a constant channel.
void add_constant_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where);
/// `load=20`: keeps only the rows whose `load` cell reads `20`.
void add_selector_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where);
/// `time` or `time:ms`: the stamps' column and unit.
void set_time_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where);

/// `position` or `position_cmd`, with the lead in mm: the velocity derived from that channel.
void set_velocity_from(ColumnMapping& mapping, const std::string& channel, double lead_mm,
                       const std::string& where);

/// The source columns the mapping reads, each once, in a stable order.
std::vector<std::string> source_columns(const ColumnMapping& mapping);

}  // namespace emadiag
