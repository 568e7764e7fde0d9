// emadiag study [--config FILE] [--quick] [--out DIR]
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "apps/cli_support.h"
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
  write_study_report(r, o.out, provenance());
  // networks deciding alone (means over the networks), then the ensembles' committees
  const auto row = [](const char* name, double fp, double fn, double mc, double ni) {
    fmt::print("  {:<22} {:>7.2f}% {:>7.2f}% {:>7.2f}% {:>7.2f}%\n", name, 100 * fp, 100 * fn,
               100 * mc, 100 * ni);
  };
  for (const ExperimentResult& e : r.splits) {
    fmt::print("split {:<19} {:>8} {:>8} {:>8} {:>8}\n", e.split, "FP", "FN", "MC", "NI");
    for (const PipelineResult* p : {&e.data_driven, &e.hybrid}) {
      auto m = p->metrics();
      row(p == &e.data_driven ? "data-driven" : "hybrid", m["fp"].mean, m["fn"].mean, m["mc"].mean,
          m["ni"].mean);
    }
    for (const PipelineResult* p : {&e.data_driven, &e.hybrid}) {
      auto m = p->committee_metrics();
      row(p == &e.data_driven ? "data-driven committee" : "hybrid committee", m["fp"].value,
          m["fn"].value, m["mc"].value, m["ni"].value);
    }
  }
  row("papers (Balaban 2009)", 0.0346, 0.0121, 0.0029, 0.038);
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
