#pragma once
// Recording MAT-files (doc/formats.md): MATLAB's v5 and v7.3 (HDF5) formats, through matio.
//
// The layout is the recording CSV's, one variable per column:
//
//   time_s       N x 1 double   the stamps, strictly increasing and uniform (as in the CSV)
//   position_m   N x 1 double   one variable per channel, named <quantity>_<unit> and holding
//   temp_nut_F   N x 1 double   its values in that unit (lib/io/recording_column.h)
//   metadata     K x 2 cell     {key, value} pairs of char, in order
//
// A file may hold several rate groups instead (3 kHz and 24 kHz of one run): each a 1 x 1
// struct whose fields are laid out so (time_s and channels), named rate_<hz>Hz when written.
//
// Reading accepts what MATLAB users make: row or column vectors of double, single, integer or
// logical class; `metadata` as a struct of char (or scalar) fields as well as a cell; a scalar
// named as a channel (`load_N = 392`) holds that channel constant, with a notice; variables that
// are none of these are ignored with a notice. Values are checked as the CSV reader checks them
// (finite, plausible, time uniform by lib/io/sample_clock.h with the stamps' resolution taken as
// zero); an InputError names the file, the variable and the element (1-based, as MATLAB counts).
// Channels come back in emadiag's canonical order (lib/channels.h, the order the simulator writes
// them) and rate groups slowest first, whatever the file's order: a v7.3 file lists its
// variables by name.
//
// A MAT-file is read and written whole: memory is the recording's doubles (plus matio's copy of
// one variable while it is converted). The file is written to PATH.part and renamed over PATH,
// so a failed write leaves no half file.
#include <string>
#include <unordered_map>
#include <vector>

#include "lib/io/recording_csv.h"
#include "lib/recording.h"
#include "lib/units.h"

namespace emadiag {

enum class MatFileVersion {
  kV5,   ///< MATLAB 5 (MATLAB 7's default, `save -v7`); Octave and scipy.io.loadmat read it
  kV73,  ///< MATLAB 7.3 (HDF5); needed for a variable over 2 GB; h5py reads it
};

struct MatWriteOptions {
  MatFileVersion version = MatFileVersion::kV5;
  /// zlib compression of each variable (both versions). Default off: on a 180 s scenario it
  /// saves 14 % of the size (sensor noise does not compress) and writes 15 times slower
  /// (doc/performance.md).
  bool compress = false;
  /// The unit each channel is written in, by channel name; SI when absent.
  std::unordered_map<std::string, Unit> units;
};

/// True when `path` ends in ".mat" (any case): the commands read and write such a path as a
/// MAT-file, anything else as CSV.
bool is_mat_path(const std::string& path);

/// Reads a whole MAT-file into a Recording (one rate group per time base). `options` as for the
/// CSV reader; notices (ignored variables, constants) are appended to *notices when given.
Recording read_recording_mat(const std::string& path, std::vector<std::string>* notices = nullptr,
                             CsvReadOptions options = {});

/// Writes `recording` (one or more rate groups) as a MAT-file.
void write_recording_mat(const std::string& path, const Recording& recording,
                         const MatWriteOptions& options = {});

/// A table of a MAT-file for `emadiag import` (lib/io/mapped_csv.h): named columns of one length.
struct MatTable {
  std::string name;  ///< the variable (a matrix or a struct); empty for the top-level vectors
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  ///< per column
  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
};

/// The tables of a MAT-file, read whole: each real matrix (a test's samples as columns, as the
/// Cranfield rig's original files hold them) with its columns named by `matrix_columns` (or
/// column1, column2, ... when empty); each 1 x 1 struct's vector fields; the top-level vectors,
/// one table. Numeric scalars and the `metadata` variable (a cell or a struct, as above) go to
/// *metadata; other variables are ignored with a notice. An InputError names the variable for a
/// matrix whose column count differs from matrix_columns' or columns of different lengths.
std::vector<MatTable> read_mat_tables(const std::string& path,
                                      const std::vector<std::string>& matrix_columns,
                                      Metadata* metadata = nullptr,
                                      std::vector<std::string>* notices = nullptr);

/// A .mat path read as a MAT-file, anything else as recording CSV (one file, one rate group).
Recording read_recording_file(const std::string& path, std::vector<std::string>* notices = nullptr,
                              CsvReadOptions options = {});

}  // namespace emadiag
