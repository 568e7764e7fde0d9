#include "study/study_markdown.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace emadiag {
namespace {

constexpr const char* kMetrics[] = {"fp", "fn", "mc", "ni"};

// "1.23 [0.50, 2.10]": a committee's figure and its interval, in percent.
std::string cell(const BootstrapFigure& f) {
  return fmt::format("{:.2f} [{:.2f}, {:.2f}]", 100 * f.value, 100 * f.lo, 100 * f.hi);
}

std::string row(const std::string& split, const std::string& model, double fit,
                const std::string& pipeline, const PipelineResult& p) {
  std::string s = fmt::format("| {} | {} | {:.2f} | {} |", split, model, fit, pipeline);
  auto m = p.committee_metrics();
  for (const char* k : kMetrics) s += fmt::format(" {} |", cell(m[k]));
  return s + "\n";
}

}  // namespace

std::string study_markdown(const StudyResult& r) {
  const StudyConfig& c = r.config;
  std::vector<std::string> conditions;
  for (const TestCondition& cond : c.conditions) conditions.push_back(cond.name());
  std::string s = fmt::format(
      "Stand `{}`{}{}; conditions {}; {} s runs, faults from {} s; {} networks x {} epochs per "
      "ensemble; seed {}.\n\n",
      c.stand,
      c.test_stands.empty() ? ""
                            : fmt::format(", test stands `{}`", fmt::join(c.test_stands, "`, `")),
      c.effects.empty() ? ""
                        : fmt::format(", effects in the truth: {}", fmt::join(c.effects, ", ")),
      fmt::join(conditions, ", "), c.duration_s, c.onset_s, c.networks, c.epochs, c.seed);
  s += fmt::format(
      "Committees of the ensembles, % of windows with the 95 % interval over {} resampled "
      "committees; fit: the model's speed predicted over {} s on {} s of the test stand's nominal "
      "runs after its identification's (compare's fit %). The data-driven pipeline does not use "
      "the model: its rows repeat.\n\n",
      kCommitteeResamples, kModelFitHorizonS, kModelFitSeconds);
  s += "| split | model | fit % | pipeline | FP | FN | MC | NI "
       "|\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < r.splits.size(); ++k)
    for (const ModelQuality& q : r.models) {
      const ExperimentResult& e = q.splits.at(k);
      const double fit = q.fit_percent.at(e.test_stand(c));
      s += row(e.split, q.model, fit, "data-driven", e.data_driven);
      s += row(e.split, q.model, fit, "hybrid", e.hybrid);
    }
  return s;
}

}  // namespace emadiag
