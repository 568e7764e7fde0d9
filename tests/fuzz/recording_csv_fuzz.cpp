// The recording CSV reader (lib/io/recording_csv.h) on arbitrary bytes: it reads the file or
// refuses it with an InputError, and reading it whole and streaming it in chunks of 7 rows agree
// (both refuse, or both give the same rows bit for bit).
#include <cstring>
#include <vector>

#include "lib/io/recording_csv.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emadiag;
  const std::string path = fuzz::as_file(data, size, ".csv");
  RateGroup whole;
  const bool whole_refused = fuzz::refused([&] { whole = read_rate_group_csv(path); });
  std::vector<std::vector<double>> streamed;
  const bool stream_refused = fuzz::refused([&] {
    RecordingCsvReader reader(path);
    CsvChunk chunk;
    while (reader.read(7, chunk) > 0) {
      streamed.resize(chunk.columns.size() + 1);
      streamed[0].insert(streamed[0].end(), chunk.time_s.begin(), chunk.time_s.end());
      for (std::size_t c = 0; c < chunk.columns.size(); ++c)
        streamed[c + 1].insert(streamed[c + 1].end(), chunk.columns[c].begin(),
                               chunk.columns[c].end());
    }
  });
  if (whole_refused != stream_refused) __builtin_trap();
  if (whole_refused) return 0;
  if (streamed.size() != whole.channels().size() + 1) __builtin_trap();
  for (std::size_t c = 0; c < whole.channels().size(); ++c) {
    const std::vector<double>& a = whole.channels()[c].samples;
    const std::vector<double>& b = streamed[c + 1];
    if (a.size() != b.size() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) != 0)
      __builtin_trap();
  }
  return 0;
}
