#include "study/study_report.h"

#include <fmt/format.h>

#include <chrono>

#include "lib/io/atomic_file.h"
#include "study/study_html.h"
#include "study/study_markdown.h"

namespace emadiag {
namespace {

constexpr const char* kHeadline[] = {"fp", "fn", "mc", "ni"};

nlohmann::json spread_json(const Spread& s) {
  return {{"mean", s.mean}, {"sd", s.sd}, {"ci95", {s.ci_lo, s.ci_hi}}};
}

/// Per true class, the fraction of its windows decided as each class (and NI).
nlohmann::json class_rates_json(const ConfusionMatrix& t) {
  nlohmann::json rates;
  for (int i = 0; i < kDiagnosisClasses; ++i) {
    const double n = t.row_total(i);
    nlohmann::json row;
    for (int k = 0; k <= kDiagnosisClasses; ++k)
      row[k < kDiagnosisClasses ? kDiagnosisClassNames[static_cast<std::size_t>(k)] : "NI"] =
          n > 0 ? t.count[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] / n : 0.0;
    rates[kDiagnosisClassNames[static_cast<std::size_t>(i)]] = row;
  }
  return rates;
}

/// The committee's figures: flat values as the per-network means are, and their intervals.
nlohmann::json committee_json(const PipelineResult& p, const std::string& swept) {
  nlohmann::json j, intervals;
  for (const auto& [k, f] : p.committee_metrics(swept)) {
    j[k] = f.value;
    if (k != "delay_s" && k != "undetected") intervals[k] = {f.lo, f.hi};
  }
  j["interval95"] = intervals;
  j["resamples"] = p.committee.resampled.size();
  j["per_class_rates"] = class_rates_json(p.committee.confusion);
  return j;
}

nlohmann::json condition_json(const ConditionBreakdown& b) {
  nlohmann::json j = {{"condition", b.condition},
                      {"windows", b.windows},
                      {"outside_training_range", b.outside_training_range},
                      {"inputs_outside", b.inputs_outside}};
  for (const auto& [k, s] : network_spreads(b.per_network))
    if (k == "fp" || k == "fn" || k == "mc" || k == "ni") j[k] = s.mean;
  const DiagnosisMetrics committee = diagnosis_metrics(b.committee);
  j["committee"] = {
      {"fp", committee.fp}, {"fn", committee.fn}, {"mc", committee.mc}, {"ni", committee.ni}};
  j["per_class_rates"] = class_rates_json(b.total());
  return j;
}

nlohmann::json pipeline_json(const PipelineResult& p, const std::string& swept = "") {
  nlohmann::json j;
  const auto m = p.metrics(swept);
  for (const auto& [k, s] : m) j[k] = s.mean;  // the interfaces' flat fractions
  nlohmann::json spreads;
  for (const auto& [k, s] : m) spreads[k] = spread_json(s);
  j["spread"] = spreads;
  j["committee"] = committee_json(p, swept);
  j["networks"] = p.per_network.size();
  j["features"] = p.features;
  j["train_windows"] = p.train_windows;
  j["test_windows"] = p.test_windows;
  j["train_seconds"] = p.train_seconds;
  j["per_class_rates"] = class_rates_json(p.total());
  if (swept.empty())
    for (const ConditionBreakdown& b : p.per_condition)
      j["per_condition"].push_back(condition_json(b));
  return j;
}

std::string csv_row(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t k = 0; k < cells.size(); ++k) out += (k ? "," : "") + cells[k];
  return out + "\n";
}

}  // namespace

nlohmann::json study_summary_json(const StudyResult& r) {
  nlohmann::json j;
  const ExperimentResult* papers = nullptr;
  for (const auto& e : r.splits)
    if (e.split == "load") papers = &e;
  if (!papers && !r.splits.empty()) papers = &r.splits.front();
  if (papers) {
    j["data_driven"] = pipeline_json(papers->data_driven);
    j["hybrid"] = pipeline_json(papers->hybrid);
    j["split"] = papers->split;
  }
  for (const auto& e : r.splits)
    j["splits"][e.split] = {{"data_driven", pipeline_json(e.data_driven)},
                            {"hybrid", pipeline_json(e.hybrid)}};
  for (const auto& e : r.sweeps)
    j["sweeps"][e.sweep_fault].push_back(
        {{"level", e.level},
         {"data_driven", pipeline_json(e.data_driven, e.sweep_fault)},
         {"hybrid", pipeline_json(e.hybrid, e.sweep_fault)}});
  j["papers_reference"] = {{"fp", 0.0346}, {"fn", 0.0121}, {"mc", 0.0029}, {"ni", 0.038}};
  j["identification"] = r.identification;
  j["seconds"] = r.seconds;
  j["peak_memory_mb"] = r.peak_memory_mb;
  j["cached"] = {{"conditions", r.conditions_cached}, {"experiments", r.experiments_cached}};
  const StudyConfig& c = r.config;
  std::vector<std::string> conditions;
  for (const auto& cond : c.conditions) conditions.push_back(cond.name());
  for (const ModelQuality& q : r.models) {
    nlohmann::json m = {
        {"model", q.model}, {"identification", q.identification}, {"fit_percent", q.fit_percent}};
    for (const ExperimentResult& e : q.splits)
      m["splits"][e.split] = {{"data_driven", committee_json(e.data_driven, "")},
                              {"hybrid", committee_json(e.hybrid, "")}};
    j["models"].push_back(m);
  }
  j["config"] = {{"seed", c.seed},           {"threads", c.threads},
                 {"stand", c.stand},         {"test_stands", c.test_stands},
                 {"effects", c.effects},     {"models", c.models},
                 {"conditions", conditions}, {"duration_s", c.duration_s},
                 {"onset_s", c.onset_s},     {"networks", c.networks},
                 {"epochs", c.epochs},       {"threshold", c.threshold},
                 {"leave_out", c.leave_out}, {"splits", c.splits},
                 {"sweeps", c.sweeps},       {"sweep_networks", c.sweep_networks},
                 {"input_scaling", c.input_scaling}};
  return j;
}

void write_study_report(StudyResult r, const std::string& dir, const nlohmann::json& provenance) {
  const auto t0 = std::chrono::steady_clock::now();
  // decision "networks": mean, sd and Student-t interval over the networks deciding alone;
  // "committee": the ensemble's committee, its value and bootstrap interval (no sd)
  std::string metrics =
      csv_row({"split", "pipeline", "decision", "metric", "mean", "sd", "ci_lo", "ci_hi"});
  std::string confusion = "split,pipeline,true_class";
  for (const char* n : kDiagnosisClassNames) confusion += std::string(",") + n;
  confusion += ",NI\n";
  for (const auto& e : r.splits)
    for (const PipelineResult* p : {&e.data_driven, &e.hybrid}) {
      for (const auto& [k, s] : p->metrics())
        metrics += csv_row({e.split, p->pipeline, "networks", k, fmt::format("{}", s.mean),
                            fmt::format("{}", s.sd), fmt::format("{}", s.ci_lo),
                            fmt::format("{}", s.ci_hi)});
      for (const auto& [k, f] : p->committee_metrics())
        metrics += csv_row({e.split, p->pipeline, "committee", k, fmt::format("{}", f.value), "",
                            fmt::format("{}", f.lo), fmt::format("{}", f.hi)});
      const ConfusionMatrix t = p->total();
      for (int i = 0; i < kDiagnosisClasses; ++i) {
        std::vector<std::string> row = {e.split, p->pipeline,
                                        kDiagnosisClassNames[static_cast<std::size_t>(i)]};
        for (double v : t.count[static_cast<std::size_t>(i)]) row.push_back(fmt::format("{}", v));
        confusion += csv_row(row);
      }
    }
  constexpr const char* kSwept[] = {"fp_i", "fn_i", "mc_i", "ni_i"};
  std::string sweeps =
      csv_row({"fault", "level", "pipeline", "fp_i", "fn_i", "mc_i", "ni_i", "fp", "fn", "mc", "ni",
               "committee_fp_i", "committee_fn_i", "committee_mc_i", "committee_ni_i"});
  for (const auto& e : r.sweeps)
    for (const PipelineResult* p : {&e.data_driven, &e.hybrid}) {
      auto m = p->metrics(e.sweep_fault);
      auto committee = p->committee_metrics(e.sweep_fault);
      std::vector<std::string> row = {e.sweep_fault, fmt::format("{}", e.level), p->pipeline};
      for (const char* k : kSwept) row.push_back(fmt::format("{}", m[k].mean));
      for (const char* k : kHeadline) row.push_back(fmt::format("{}", m[k].mean));
      for (const char* k : kSwept) row.push_back(fmt::format("{}", committee[k].value));
      sweeps += csv_row(row);
    }
  write_file_atomically(dir + "/metrics.csv", metrics);
  write_file_atomically(dir + "/confusion.csv", confusion);
  write_file_atomically(dir + "/sweeps.csv", sweeps);
  write_file_atomically(dir + "/report.html", study_report_html(r));
  write_file_atomically(dir + "/summary.md", study_markdown(r));
  // last, with the time of everything before it
  r.seconds["report"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = study_summary_json(r);
  if (!provenance.is_null()) summary["emadiag"] = provenance;
  write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n");
}

}  // namespace emadiag
