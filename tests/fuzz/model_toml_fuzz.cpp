// The model TOML reader (lib/model/model_toml.h) on arbitrary bytes: it gives a model or refuses
// with an InputError; a model it gives writes and reads back to the same text.
#include "lib/model/model_toml.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emadiag;
  const std::string text(reinterpret_cast<const char*>(data), size);
  EmaModel model;
  if (fuzz::refused([&] { model = parse_model_toml(text, "fuzz.toml"); })) return 0;
  const std::string written = model_to_toml(model);
  if (model_to_toml(parse_model_toml(written, "written.toml")) != written) __builtin_trap();
  return 0;
}
