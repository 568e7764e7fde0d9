// The study configuration reader (study/study_config.h) on arbitrary bytes: a configuration or
// an InputError.
#include "study/study_config.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emadiag;
  const std::string path = fuzz::as_file(data, size, ".toml");
  fuzz::refused([&] { StudyConfig::from_toml(path); });
  return 0;
}
