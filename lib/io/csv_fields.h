#pragma once
// The fields of one CSV line as loggers, spreadsheets and R write them: comma, semicolon or tab
// separated (the header decides), a field optionally in double quotes (R's write.csv quotes its
// header and text cells; a separator inside quotes is part of the field), blanks and a trailing
// CR (Windows line ends) trimmed, a UTF-8 byte-order mark at the start of the file dropped.
//
// Fields are views into the line. A quoted field's view is its inside; a doubled quote ("") in it
// stays doubled, which only text compared against text (a segment selector) could notice.
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace emadiag {

/// The header's separator: ',' unless the line holds none and holds ';' or a tab.
char detect_csv_separator(std::string_view header_line);

/// `line` without a leading UTF-8 byte-order mark (EF BB BF).
std::string_view without_byte_order_mark(std::string_view line);

/// Clears `fields` and fills it with the trimmed, unquoted fields of `line`. Returns false when a
/// quoted field is not closed on the line.
bool split_csv_fields(std::string_view line, char separator, std::vector<std::string_view>& fields);

/// A metadata line `# key: value` (the text after '#'): key and value trimmed; a line without a
/// colon is a key with an empty value.
std::pair<std::string, std::string> metadata_entry(std::string_view after_hash);

/// Blanks and a trailing CR trimmed from both ends.
std::string_view trim_csv_blank(std::string_view s);

/// A cell as an error message quotes it: at most 40 bytes, control bytes (a NUL among them)
/// written as \xNN, and the cell's length when it was cut ('abc...' (10485760 bytes)).
std::string cell_excerpt(std::string_view cell);

/// Why `cell` is not a number parse_whole_number takes, for an error message: a magnitude a
/// double cannot hold ('1e309' overflows, '1e-400' underflows: write 0) or not a number at all.
std::string why_not_a_number(std::string_view cell);

/// The longest line the CSV readers take [bytes]: a header of 100 000 columns is 1.1 MB.
inline constexpr std::size_t kMaxCsvLineBytes = 16u << 20;

/// InputError "PATH:LINE: the line is N bytes long, ..." when `bytes` > kMaxCsvLineBytes.
void check_csv_line_length(const std::string& path, long line, std::size_t bytes);

/// Why a data row that ends at the end of the file rather than at a line end is refused: a file
/// cut short while it was written ends so, and a number cut mid-way (300.3 of 300.3919) reads
/// as another number.
inline constexpr const char* kUnterminatedLastRow =
    "the last row has no line end: the file may have been cut short while it was written (a "
    "number cut mid-way reads as another number); if the file is complete, end it with a newline";

}  // namespace emadiag
