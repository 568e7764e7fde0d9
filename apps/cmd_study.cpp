// emadiag study [--config FILE] [--quick] [--out DIR]
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "apps/commands.h"
#include "lib/error.h"
#include "lib/io/output_directory.h"
#include "study/study.h"
#include "study/study_report.h"

namespace emadiag::cli {
namespace {

struct StudyOptions {
  std::string config, out = "out/study";
  bool quick = false;
  int threads = 0;
};

void run_study_command(const StudyOptions& o) {
  StudyConfig c = o.quick ? StudyConfig::quick() : StudyConfig::defaults();
  if (!o.config.empty()) c = StudyConfig::from_toml(o.config, c);
  if (o.threads > 0) c.threads = o.threads;
  c.validate();
  create_output_directory("--out", o.out);
  const auto t0 = std::chrono::steady_clock::now();
  StudyResult r = run_study(c, o.out, [](const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  });
  write_study_report(r, o.out);
  for (const ExperimentResult& e : r.splits) {
    auto dd = e.data_driven.metrics(), hy = e.hybrid.metrics();
    fmt::print("split {:<12} {:>12} {:>8} {:>8} {:>8}\n", e.split, "FP", "FN", "MC", "NI");
    fmt::print("  data-driven {:>11.2f}% {:>7.2f}% {:>7.2f}% {:>7.2f}%\n", 100 * dd["fp"].mean,
               100 * dd["fn"].mean, 100 * dd["mc"].mean, 100 * dd["ni"].mean);
    fmt::print("  hybrid      {:>11.2f}% {:>7.2f}% {:>7.2f}% {:>7.2f}%\n", 100 * hy["fp"].mean,
               100 * hy["fn"].mean, 100 * hy["mc"].mean, 100 * hy["ni"].mean);
  }
  fmt::print("papers (seed 001)   3.46%    1.21%    0.29%    3.80%\n");
  fmt::print(
      "study: {:.1f} s, peak memory {:.0f} MB; report {}/report.html, summary {}/summary.json\n",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
      r.peak_memory_mb, o.out, o.out);
}

}  // namespace

void add_study(CLI::App& app) {
  static StudyOptions o;
  auto* cmd = app.add_subcommand(
      "study", "the comparative study, hybrid vs data-driven (default: the papers' study)");
  cmd->add_option("--config", o.config, "study TOML (keys: see doc/study.md); overrides defaults");
  cmd->add_option("--out", o.out, "output directory (default out/study); its cache/ resumes runs");
  cmd->add_flag("--quick", o.quick, "a reduced study (4 conditions of 60 s, 5 networks)");
  cmd->add_option("--threads", o.threads, "threads (default 2, or the config's)")
      ->check(CLI::PositiveNumber);
  cmd->callback([]() { run_study_command(o); });
}

}  // namespace emadiag::cli
