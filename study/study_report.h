#pragma once
// What a study writes (doc/study.md), each file whole or not at all:
//   DIR/summary.json   {"data_driven": {"fp", "fn", "mc", "ni", ...}, "hybrid": {...}} for the
//                      papers' split (fractions, means over the networks; "committee" within each:
//                      the ensemble's committee, with "interval95"), then every split and sweep
//                      point with spreads and confidence intervals, timings, the identified model
//   DIR/metrics.csv    split, pipeline, decision (networks: mean, sd, Student-t interval over
//                      the networks; committee: the ensemble's value and bootstrap interval),
//                      metric, mean, sd, ci_lo, ci_hi
//   DIR/confusion.csv  split, pipeline, true class, counts per decided class (summed over networks)
//   DIR/sweeps.csv     fault, level, pipeline, FP/FN/MC/NI of the swept fault and overall (means),
//                      then the committee's FP/FN/MC/NI of the swept fault
//   DIR/report.html    one self-contained page: the metrics side by side, confusion matrices,
//                      per-class rates, the sweep curves (inline SVG), the model-quality axis,
//                      the verdict in words
//   DIR/summary.md     the committees' figures per split and model (study/study_markdown.h)
#include <nlohmann/json.hpp>
#include <string>

#include "study/study.h"

namespace emadiag {

nlohmann::json study_summary_json(const StudyResult& result);
/// Writes every file above; summary.json last, with seconds.report (the other files' time) and,
/// when `provenance` is not null, the key "emadiag" holding it (what wrote the study: the CLI's
/// version, JSON format and command line, doc/formats.md).
void write_study_report(StudyResult result, const std::string& out_dir,
                        const nlohmann::json& provenance = nullptr);

}  // namespace emadiag
