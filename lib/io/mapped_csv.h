#pragma once
// A user's CSV read through a ColumnMapping (lib/io/column_mapping.h) into recordings.
//
// The file may be any logger's or spreadsheet's table (lib/io/csv_fields.h: BOM, quotes, CRLF,
// ';' or tab); only the columns the mapping names are read, and text is allowed in the others.
// Rows pass the selectors, then split into segments where the `segments.by` column changes (each
// segment's clock may restart, as a logger's cycle counter does). In each segment the stamps are
// scaled to seconds, cut to [from_s, to_s] after its first stamp, and checked by a SampleClock;
// a clock that fails is refused with the row, or, with `resample`, interpolated linearly onto
// the uniform grid of its median step, with a notice saying how far off it was. Channels are the
// mapping's linear combinations converted to SI; constants fill a channel the file lacks.
//
// The whole file is held in memory as the mapped columns' doubles (8 bytes a cell): this path is
// for loggers' files; the canonical recordings of doc/datasets.md stream through
// RecordingCsvReader.
#include <string>
#include <vector>

#include "lib/io/column_mapping.h"
#include "lib/recording.h"

namespace emadiag {

struct MappedRecording {
  /// "group=3" for a segment, empty for a whole file.
  std::string label;
  long first_line = 0, last_line = 0;  ///< of the source file (a MAT-file's table: rows), 1-based
  bool resampled = false;
  Recording recording;  ///< one rate group; metadata: the file's, then source, segment, columns
};

/// Every segment of `path` that keeps at least two rows. An InputError names the file, row and
/// column for a missing column (listing the file's), a cell that is not a number, time that does
/// not increase within a segment, or a clock that is not uniform (without `resample`).
std::vector<MappedRecording> read_mapped_csv(const std::string& path, const ColumnMapping& mapping,
                                             std::vector<std::string>* notices = nullptr);

/// The same for a MAT-file (lib/io/recording_mat.h read_mat_tables): every table (each matrix,
/// struct of vectors, the top-level vectors) is read as a CSV of those columns would be, rows
/// numbered from 1 within it, messages naming the file and variable; a table without the time
/// column takes its stamps from [time] rate_hz. Each matrix is a recording of its own (labelled
/// "variable=NAME") unless [segments] by splits it; numeric scalars become file metadata.
std::vector<MappedRecording> read_mapped_mat(const std::string& path, const ColumnMapping& mapping,
                                             std::vector<std::string>* notices = nullptr);

/// `label` made safe for a file name: "group=3" -> "group_3".
std::string file_safe_label(const std::string& label);

}  // namespace emadiag
