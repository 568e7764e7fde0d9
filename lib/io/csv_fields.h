#pragma once
// The fields of one CSV line as loggers, spreadsheets and R write them: comma, semicolon or tab
// separated (the header decides), a field optionally in double quotes (R's write.csv quotes its
// header and text cells; a separator inside quotes is part of the field), blanks and a trailing
// CR (Windows line ends) trimmed, a UTF-8 byte-order mark at the start of the file dropped.
//
// Fields are views into the line. A quoted field's view is its inside; a doubled quote ("") in it
// stays doubled, which only text compared against text (a segment selector) could notice.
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

/// Why a data row that ends at the end of the file rather than at a line end is refused: a file
/// cut short while it was written ends so, and a number cut mid-way (300.3 of 300.3919) reads
/// as another number.
inline constexpr const char* kUnterminatedLastRow =
    "the last row has no line end: the file may have been cut short while it was written (a "
    "number cut mid-way reads as another number); if the file is complete, end it with a newline";

}  // namespace emadiag
