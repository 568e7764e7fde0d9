#include "apps/cli_support.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/io/recording_mat.h"

namespace emadiag::cli {

namespace {

// The JSON outputs' format, raised when a key changes meaning or goes (doc/formats.md).
constexpr int kJsonFormat = 1;

std::string& command_line() {
  static std::string line;
  return line;
}

}  // namespace

std::string_view version() {
  return EMADIAG_VERSION;
}

void set_command_line(int argc, const char* const* argv) {
  std::vector<std::string_view> words(argv, argv + argc);
  command_line() = fmt::format("{}", fmt::join(words, " "));
}

nlohmann::json provenance() {
  return {
      {"version", std::string(version())}, {"format", kJsonFormat}, {"command", command_line()}};
}

void write_json(const std::string& path, const nlohmann::json& value) {
  nlohmann::json out = value;
  if (out.is_object()) out["emadiag"] = provenance();
  write_file_atomically(path, out.dump(2) + "\n");
}

void add_switch(CLI::App* app, const std::string& on_name, const std::string& off_name, bool& value,
                const std::string& on_help, const std::string& off_help) {
  CLI::Option* on = app->add_flag_callback(
      on_name, [&value] { value = true; }, on_help);
  app->add_flag_callback(
         off_name, [&value] { value = false; }, off_help)
      ->excludes(on);
}

std::vector<Recording> read_recordings(const std::vector<std::string>& paths,
                                       const RecordingNeeds& needs) {
  std::vector<Recording> out;
  for (const std::string& path : paths) {
    std::vector<std::string> notices;
    Recording r = read_recording_file(path, &notices);
    for (const std::string& n : notices) fmt::print(stderr, "notice: {}\n", n);
    if (needs.keep_seconds > 0.0)
      for (RateGroup& g : r.groups)
        for (Channel& c : g.channels())
          c.samples.resize(std::min(
              c.samples.size(), static_cast<std::size_t>(needs.keep_seconds * g.sample_rate_hz())));
    const RateGroup* g = r.group_of("velocity");
    if (g && g->duration_s() < needs.min_seconds)
      throw InputError(fmt::format("{}: {:.3f} s of data; {} needs at least {:g} s", path,
                                   g->duration_s(), needs.task, needs.min_seconds));
    if (g) {
      double lo = INFINITY, hi = -INFINITY;
      for (double w : g->channel("velocity").samples) lo = std::min(lo, w), hi = std::max(hi, w);
      if (hi - lo < 1.0)
        throw InputError(
            fmt::format("{}: the shaft barely moves (speed {:.3g} to {:.3g} rad/s): nothing for "
                        "{} to fit a model of the motion to",
                        path, lo, hi, needs.task));
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace emadiag::cli
