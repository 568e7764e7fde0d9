// The column mapping reader (lib/io/column_mapping.h, `emadiag import --map`) on arbitrary
// bytes: a mapping or an InputError.
#include "lib/io/column_mapping.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emadiag;
  const std::string path = fuzz::as_file(data, size, ".toml");
  fuzz::refused([&] { read_column_mapping(path); });
  return 0;
}
