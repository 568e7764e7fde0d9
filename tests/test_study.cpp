// The study: configuration errors name their key, the quick study's metrics are pinned, a rerun
// resumes from the cache with the same numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>

#include "lib/error.h"
#include "study/study.h"
#include "study/study_report.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

using testing::TempDir;

std::string config_error(const std::string& toml) {
  TempDir dir("study-config");
  const std::string path = dir.file("bad.toml");
  std::ofstream(path) << toml;
  try {
    StudyConfig::from_toml(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StudyConfig, BadKeysAndValuesAreNamed) {
  EXPECT_NE(config_error("[classifier]\nnetwork = 3\n").find("'classifier.network': unknown key"),
            std::string::npos);
  EXPECT_NE(config_error("[classifier]\nnetworks = 0\n").find("'classifier.networks'"),
            std::string::npos);
  EXPECT_NE(config_error("[data]\nconditions = [\"sine-constant-low\"]\n").find("'splits.names'"),
            std::string::npos);  // the load split needs high-load conditions too
  EXPECT_NE(
      config_error("[data]\nconditions = [\"sine-constant-medium\"]\n").find("data.conditions"),
      std::string::npos);
  EXPECT_NE(config_error("[splits]\nnames = [\"random\"]\n").find("unknown split 'random'"),
            std::string::npos);
  EXPECT_NE(config_error("[sweeps]\ntc_drift = [0.02, -1]\n").find("'sweeps.tc_drift'"),
            std::string::npos);
  EXPECT_NE(config_error("seed = \"one\"\n").find("'seed': expected an integer"),
            std::string::npos);
  EXPECT_NE(config_error("[classifier\n").find("bad.toml:"), std::string::npos);
  EXPECT_NE(config_error("[classifier]\nleave_out = [\"FJ\"]\n")
                .find("'classifier.leave_out': 'FJ' is not one of the papers' features"),
            std::string::npos);
  EXPECT_NE(config_error("[classifier]\nleave_out = [\"FI\", \"FI\"]\n").find("listed twice"),
            std::string::npos);
  // A typo'd size is an error, not a run that never ends.
  EXPECT_NE(config_error("[data]\nduration_s = 1e30\n").find("'data.duration_s': at most 3600 s"),
            std::string::npos);
  EXPECT_NE(config_error("threads = 100000\n").find("'threads': between 1 and 256"),
            std::string::npos);
  EXPECT_NE(config_error("[classifier]\nvalidation_fraction = 0.6\n")
                .find("'classifier.validation_fraction'"),
            std::string::npos);
  EXPECT_NE(config_error("[classifier]\nmax_validation_failures = 0\n")
                .find("'classifier.max_validation_failures'"),
            std::string::npos);
  EXPECT_NE(config_error("[classifier]\ninput_scaling = \"zscore\"\n")
                .find("'classifier.input_scaling': expected \"standardize\" or \"mapminmax\""),
            std::string::npos);
  EXPECT_NE(config_error("[hybrid]\nmodel = [\"true\"]\n").find("'hybrid.model': unknown key"),
            std::string::npos);
  EXPECT_NE(config_error("[data]\nstand = 3\n").find("'data.stand': expected a string"),
            std::string::npos);
  EXPECT_EQ(config_error("[classifier]\nnetworks = 3\n[data]\nonset_s = 60.0\n"), "");
}

// Golden FP, FN, MC, NI of one split and pipeline.
struct Golden {
  const char* split;
  bool hybrid;
  double fp, fn, mc, ni;
};
// A figure of a pipeline's result and the tolerance it is held to.
struct Held {
  double value, tolerance;
};
using Figure = std::function<Held(const PipelineResult&, const std::string& metric)>;

void expect_golden(const StudyResult& r, const std::vector<Golden>& golden, const char* what,
                   const Figure& figure) {
  for (const Golden& g : golden) {
    const ExperimentResult& e = r.splits[std::string(g.split) == "load" ? 0 : 1];
    ASSERT_EQ(e.split, g.split);
    const PipelineResult& p = g.hybrid ? e.hybrid : e.data_driven;
    const double expected[] = {g.fp, g.fn, g.mc, g.ni};
    const char* names[] = {"fp", "fn", "mc", "ni"};
    for (int k = 0; k < 4; ++k) {
      const Held h = figure(p, names[k]);
      EXPECT_NEAR(h.value, expected[k], h.tolerance)
          << what << " " << g.split << " " << p.pipeline << " " << names[k];
      std::printf("%s %s %s %s = %.4f (tolerance %.4f)\n", what, g.split, p.pipeline.c_str(),
                  names[k], h.value, h.tolerance);
    }
  }
}

// The quick study (4 conditions of 60 s, 5 networks of 100 epochs), end to end. Golden means from
// this configuration (the hybrid's refreshed on 2026-12-17: they had been left at their values from
// before the identification's defaults changed, which the tolerance had absorbed); the tolerance is
// 3 standard errors of the 5-network mean (floored at 0.01): the study is bit-for-bit repeatable on
// one machine, while another instruction set may round differently, move RPROP's signs and so draw
// other networks from the same distribution.
void expect_golden_metrics(const StudyResult& r) {
  expect_golden(r,
                {{"load", false, 0.3186, 0.0155, 0.0395, 0.2380},
                 {"load", true, 0.0786, 0.0189, 0.0017, 0.0386},
                 {"time_blocks", false, 0.0073, 0.0000, 0.0218, 0.0388},
                 {"time_blocks", true, 0.0259, 0.0003, 0.0032, 0.0218}},
                "networks", [](const PipelineResult& p, const std::string& metric) {
                  const Spread s = p.metrics()[metric];
                  return Held{s.mean, std::max(0.01, 3 * s.sd / std::sqrt(5.0))};
                });
}

// The ensembles' committees of the same configuration, each from its kCommitteeResamples
// bootstrap committees. Tolerance: half the width of the committee's bootstrap interval (floored
// at 0.01), the spread of committees drawn from these networks, for the same reason as above.
void expect_golden_committees(const StudyResult& r) {
  for (const ExperimentResult& e : r.splits)
    for (const PipelineResult* p : {&e.data_driven, &e.hybrid})
      ASSERT_EQ(p->committee.resampled.size(), static_cast<std::size_t>(kCommitteeResamples));
  expect_golden(r,
                {{"load", false, 0.4746, 0.0085, 0.0028, 0.1300},
                 {"load", true, 0.0190, 0.0212, 0.0000, 0.0067},
                 {"time_blocks", false, 0.0054, 0.0000, 0.0187, 0.0302},
                 {"time_blocks", true, 0.0043, 0.0000, 0.0000, 0.0117}},
                "committee", [](const PipelineResult& p, const std::string& metric) {
                  const BootstrapFigure f = p.committee_metrics()[metric];
                  return Held{f.value, std::max(0.01, (f.hi - f.lo) / 2)};
                });
}

// Per test condition: the parts add up to the whole, network by network; and FI leaves the
// training range exactly where the load does (training: 900 lbf constant, FI = 4.0 kN, and an 860
// lbf triangle spring, k A / 2 = 1.9 kN): the 1800 lbf constant load (8.0 kN) in every window, the
// 1725 lbf triangle spring (3.8 kN) in none.
void expect_condition_breakdown(const ExperimentResult& load_split) {
  for (const PipelineResult* p : {&load_split.data_driven, &load_split.hybrid}) {
    ASSERT_EQ(p->per_condition.size(), 2u);
    for (std::size_t n = 0; n < p->per_network.size(); ++n) {
      ConfusionMatrix sum;
      for (const ConditionBreakdown& b : p->per_condition) sum += b.per_network[n];
      EXPECT_EQ(sum.count, p->per_network[n].count) << p->pipeline << " network " << n;
    }
    ConfusionMatrix committee;
    for (const ConditionBreakdown& b : p->per_condition) committee += b.committee;
    EXPECT_EQ(committee.count, p->committee.confusion.count) << p->pipeline << " committee";
    EXPECT_EQ(p->per_condition[0].condition, "sine-constant-high");
    EXPECT_EQ(p->per_condition[0].inputs_outside.at("FI"), 1.0);
    EXPECT_EQ(p->per_condition[0].outside_training_range, 1.0);
    EXPECT_EQ(p->per_condition[1].condition, "triangle-spring-high");
    EXPECT_EQ(p->per_condition[1].inputs_outside.count("FI"), 0u);
    EXPECT_EQ(p->per_condition[0].windows + p->per_condition[1].windows, p->test_windows);
  }
}

// A rerun reads everything from the cache and gives the same numbers.
void expect_resume(const StudyConfig& c, const std::string& dir, const StudyResult& r) {
  const StudyResult again = run_study(c, dir);
  EXPECT_EQ(again.conditions_cached, 4);
  EXPECT_EQ(again.experiments_cached, 8);
  const nlohmann::json a = study_summary_json(again), b = study_summary_json(r);
  EXPECT_EQ(a["data_driven"]["fp"], b["data_driven"]["fp"]);
  EXPECT_EQ(a["hybrid"]["ni"], b["hybrid"]["ni"]);
  EXPECT_EQ(a["data_driven"]["per_condition"], b["data_driven"]["per_condition"]);
  EXPECT_EQ(a["hybrid"]["committee"], b["hybrid"]["committee"]);
}

// A cache file that cannot be read (cut short, overwritten) is generated again, said in the
// progress, and the numbers stay the same: the condition's windows and the model are deterministic.
void expect_damaged_cache_regenerated(const StudyConfig& c, const std::string& dir,
                                      const StudyResult& r) {
  const std::string windows = dir + "/cache/" + c.conditions[0].name() + ".windows.csv";
  std::filesystem::resize_file(windows, std::filesystem::file_size(windows) / 3);
  // cut at a line boundary, its first half of lines kept (issue 32 item 7: it was used as
  // cached, and the committee's FP moved 0.475 -> 0.000)
  const std::string at_a_line = dir + "/cache/" + c.conditions[1].name() + ".windows.csv";
  const std::string text = testing::read_text(at_a_line);
  std::size_t cut = 0;
  for (std::size_t n = std::count(text.begin(), text.end(), '\n') / 2; n > 0; --n)
    cut = text.find('\n', cut) + 1;
  std::ofstream(at_a_line, std::ios::trunc) << text.substr(0, cut);
  for (const auto& f : std::filesystem::directory_iterator(dir + "/cache"))
    if (f.path().extension() == ".toml") std::ofstream(f.path()) << "garbage\n";
  std::vector<std::string> lines;
  const StudyResult again = run_study(c, dir, [&](const std::string& l) { lines.push_back(l); });
  EXPECT_EQ(again.conditions_cached, 2);
  const auto said = [&](const std::string& what) {
    return std::any_of(lines.begin(), lines.end(),
                       [&](const std::string& l) { return l.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(said("(a damaged cache): generated again"));
  EXPECT_TRUE(said("the cache was cut short (a damaged cache): generated again"));
  EXPECT_TRUE(said(": identified again"));
  const nlohmann::json a = study_summary_json(again), b = study_summary_json(r);
  EXPECT_EQ(a["data_driven"]["fp"], b["data_driven"]["fp"]);
  EXPECT_EQ(a["hybrid"]["ni"], b["hybrid"]["ni"]);
}

// An ablation, FI left out: the windows come from the cache, FI is no longer an input, and the
// 1800 lbf constant load's windows are no longer all outside the training range.
void expect_ablation(StudyConfig c, const std::string& dir, const StudyResult& r) {
  c.leave_out = {"FI"};
  c.sweeps.clear();
  const StudyResult without_fi = run_study(c, dir);
  EXPECT_EQ(without_fi.conditions_cached, 4);
  EXPECT_EQ(without_fi.experiments_cached, 0);
  const PipelineResult& dd = without_fi.splits[0].data_driven;
  EXPECT_EQ(dd.features.size(), 8u);
  EXPECT_EQ(std::count(dd.features.begin(), dd.features.end(), "FI"), 0);
  EXPECT_EQ(without_fi.splits[0].hybrid.features.size(), r.splits[0].hybrid.features.size() - 1);
  EXPECT_EQ(dd.per_condition[0].inputs_outside.count("FI"), 0u);
  EXPECT_LT(dd.per_condition[0].outside_training_range, 1.0);
}

// The report files, whole, and nothing in the page fetched from a network.
void expect_report(const StudyResult& r, const TempDir& dir) {
  write_study_report(r, dir.path().string());
  for (const char* f :
       {"summary.json", "report.html", "metrics.csv", "confusion.csv", "sweeps.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir.file(f))) << f;
  const std::string html = testing::read_text(dir.file("report.html"));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("By test condition"), std::string::npos);
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = html.find(what); at != std::string::npos; at = html.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("http"), count("xmlns=\"http://www.w3.org/2000/svg\""));
}

TEST(Study, QuickStudyMetricsAreStableAndResumeFromTheCache) {
  TempDir dir("study-quick");
  const StudyConfig c = StudyConfig::quick();
  const StudyResult r = run_study(c, dir.path().string());
  ASSERT_EQ(r.splits.size(), 2u);
  ASSERT_EQ(r.sweeps.size(), 6u);
  EXPECT_EQ(r.conditions_cached, 0);
  expect_golden_metrics(r);
  expect_golden_committees(r);
  expect_condition_breakdown(r.splits[0]);
  // the sweep's own metrics exist for the swept fault
  EXPECT_TRUE(r.sweeps.front().data_driven.metrics(r.sweeps.front().sweep_fault).count("fn_i"));
  expect_resume(c, dir.path().string(), r);
  expect_damaged_cache_regenerated(c, dir.path().string(), r);
  expect_ablation(c, dir.path().string(), r);
  expect_report(r, dir);
}

}  // namespace
}  // namespace emadiag
