#include "study/study_html.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>

#include "lib/report/svg_plot.h"

namespace emadiag {
namespace {

constexpr const char* kDataDrivenColor = "#1f77b4";
constexpr const char* kHybridColor = "#d62728";
constexpr const char* kPaperColor = "#7f7f7f";
constexpr const char* kDataDrivenCommitteeColor = "#9ecae1";
constexpr const char* kHybridCommitteeColor = "#f4a6a6";
constexpr const char* kMetricNames[] = {"fp", "fn", "mc", "ni"};
constexpr double kPapers[] = {0.0346, 0.0121, 0.0029, 0.038};

// An end of a rate's 95 % interval as the report shows it: inside [0, 1] like the rate itself
// (Student's t on five networks can reach past it; summary.json keeps the raw interval).
double shown_bound(double rate) {
  return std::clamp(rate, 0.0, 1.0);
}

// A rate's mean, its standard deviation over the networks and its 95 % interval.
std::string percent(const Spread& s) {
  return fmt::format("{:.2f} % <span class=\"ci\">&plusmn;{:.2f} [{:.2f}, {:.2f}]</span>",
                     100 * s.mean, 100 * s.sd, 100 * shown_bound(s.ci_lo),
                     100 * shown_bound(s.ci_hi));
}

// The committee's value and its bootstrap interval.
std::string percent(const BootstrapFigure& f) {
  return fmt::format("{:.2f} % <span class=\"ci\">[{:.2f}, {:.2f}]</span>", 100 * f.value,
                     100 * f.lo, 100 * f.hi);
}

/// A figure as the verdict compares it: its value and 95 % interval.
struct Ranged {
  double value, lo, hi;
};
Ranged ranged(const Spread& s) {
  return {s.mean, s.ci_lo, s.ci_hi};
}
Ranged ranged(const BootstrapFigure& f) {
  return {f.value, f.lo, f.hi};
}

/// "better", "worse" or "no different" by the two 95 % intervals (lower is better).
std::string compare(const Ranged& hybrid, const Ranged& dd) {
  if (hybrid.hi < dd.lo) return "better";
  if (hybrid.lo > dd.hi) return "worse";
  return "not significantly different";
}

/// One sentence: the hybrid against the data-driven pipeline on FP, FN, MC and NI.
template <class Metrics>
std::string comparison(const Metrics& dd, const Metrics& hy) {
  std::vector<std::string> parts;
  const char* words[] = {"false positives", "false negatives", "misclassification",
                         "non-identification"};
  for (int k = 0; k < 4; ++k) {
    const Ranged h = ranged(hy.at(kMetricNames[k])), d = ranged(dd.at(kMetricNames[k]));
    parts.push_back(fmt::format("<b>{}</b> in {} ({:.2f} % vs {:.2f} %)", compare(h, d), words[k],
                                100 * h.value, 100 * d.value));
  }
  std::string s;
  for (std::size_t k = 0; k < parts.size(); ++k)
    s += (k == 0 ? "" : k + 1 == parts.size() ? " and " : ", ") + parts[k];
  return s;
}

std::string verdict(const ExperimentResult& e) {
  return fmt::format(
      "<p class=\"verdict\">Split <b>{}</b>: networks deciding alone, the hybrid pipeline is {} "
      "than the data-driven one (95 % intervals over the networks). As committees of their "
      "ensembles, it is {} (95 % intervals over committees resampled from the networks).</p>",
      html_escape(e.split), comparison(e.data_driven.metrics(), e.hybrid.metrics()),
      comparison(e.data_driven.committee_metrics(), e.hybrid.committee_metrics()));
}

std::string metrics_table(const ExperimentResult& e) {
  auto dd = e.data_driven.metrics(), hy = e.hybrid.metrics();
  auto cd = e.data_driven.committee_metrics(), ch = e.hybrid.committee_metrics();
  std::string s = fmt::format(
      "<table><tr><th rowspan=\"2\">metric</th><th colspan=\"2\">networks deciding alone: mean "
      "&plusmn;sd [95 % interval]</th><th colspan=\"2\">the ensemble's committee of {} "
      "[bootstrap 95 %]</th><th rowspan=\"2\">papers (Balaban et al., EMA "
      "diagnostics)</th></tr><tr><th>data-driven"
      "</th><th>hybrid</th><th>data-driven</th><th>hybrid</th></tr>",
      e.data_driven.per_network.size());
  const char* labels[] = {"FP", "FN", "MC", "NI"};
  for (int k = 0; k < 4; ++k) {
    const char* m = kMetricNames[k];
    s += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2f} %"
        "</td></tr>",
        labels[k], percent(dd[m]), percent(hy[m]), percent(cd[m]), percent(ch[m]),
        100 * kPapers[k]);
  }
  for (const char* k : {"isolation_component", "isolation_sensor", "accuracy"})
    s += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td></td></tr>", k,
                     percent(dd[k]), percent(hy[k]), percent(cd[k]), percent(ch[k]));
  s += fmt::format(
      "<tr><td>undetected</td><td>{}</td><td>{}</td><td>{:.2f} %</td><td>{:.2f} %</td><td></td>"
      "</tr><tr><td>detection delay</td><td>{:.2f} s &plusmn;{:.2f}</td><td>{:.2f} s "
      "&plusmn;{:.2f}</td><td>{:.2f} s</td><td>{:.2f} s</td><td></td></tr>",
      percent(dd["undetected"]), percent(hy["undetected"]), 100 * cd["undetected"].value,
      100 * ch["undetected"].value, dd["delay_s"].mean, dd["delay_s"].sd, hy["delay_s"].mean,
      hy["delay_s"].sd, cd["delay_s"].value, ch["delay_s"].value);
  s += fmt::format(
      "<tr><td>windows (train / test)</td><td colspan=\"2\">{} / {}</td><td colspan=\"2\">"
      "</td><td></td></tr><tr><td>inputs</td><td>{}</td><td>{}</td><td colspan=\"2\"></td>"
      "<td></td></tr></table>",
      e.data_driven.train_windows, e.data_driven.test_windows, e.data_driven.features.size(),
      e.hybrid.features.size());
  return s;
}

std::string metric_bars(const ExperimentResult& e) {
  auto dd = e.data_driven.metrics(), hy = e.hybrid.metrics();
  auto cd = e.data_driven.committee_metrics(), ch = e.hybrid.committee_metrics();
  PlotSeries a{"data-driven", {}, {}, {}, {}, kDataDrivenColor};
  PlotSeries b{"hybrid", {}, {}, {}, {}, kHybridColor};
  PlotSeries ca{"data-driven committee", {}, {}, {}, {}, kDataDrivenCommitteeColor};
  PlotSeries cb{"hybrid committee", {}, {}, {}, {}, kHybridCommitteeColor};
  PlotSeries p{"papers", {}, {}, {}, {}, kPaperColor};
  const auto add = [](PlotSeries& series, const Ranged& r) {
    series.y.push_back(100 * r.value);
    series.lo.push_back(100 * shown_bound(r.lo)), series.hi.push_back(100 * shown_bound(r.hi));
  };
  for (const char* m : kMetricNames) {
    add(a, ranged(dd[m])), add(b, ranged(hy[m]));
    add(ca, ranged(cd[m])), add(cb, ranged(ch[m]));
  }
  for (double v : kPapers) p.y.push_back(100 * v);
  PlotAxes axes{"FP, FN, MC, NI: " + e.split + " split", "", "% of windows"};
  axes.y_min = 0, axes.width = 560;
  return svg_bar_chart(axes, {"FP", "FN", "MC", "NI"}, {a, b, ca, cb, p});
}

/// A confusion matrix as a heat map, its counts divided by `per`.
std::string confusion(const ConfusionMatrix& t, double per, const std::string& title) {
  const double n = std::max(1.0, per);
  std::vector<std::string> rows, cols;
  std::vector<std::vector<double>> v;
  for (const char* c : kDiagnosisClassNames) rows.push_back(c), cols.push_back(c);
  cols.push_back("NI");
  for (const auto& r : t.count) {
    std::vector<double> row;
    for (double x : r) row.push_back(x / n);
    v.push_back(row);
  }
  return svg_heat_map(title + " (rows: truth)", rows, cols, v, 0);
}

std::string class_rates(const ExperimentResult& e) {
  std::vector<std::string> cats;
  std::vector<PlotSeries> series = {
      {"data-driven", {}, {}, {}, {}, kDataDrivenColor},
      {"hybrid", {}, {}, {}, {}, kHybridColor},
      {"data-driven committee", {}, {}, {}, {}, kDataDrivenCommitteeColor},
      {"hybrid committee", {}, {}, {}, {}, kHybridCommitteeColor}};
  const ConfusionMatrix t[] = {e.data_driven.total(), e.hybrid.total(),
                               e.data_driven.committee.confusion, e.hybrid.committee.confusion};
  for (int i = 0; i < kDiagnosisClasses; ++i) {
    cats.push_back(kDiagnosisClassNames[static_cast<std::size_t>(i)]);
    const auto u = static_cast<std::size_t>(i);
    for (std::size_t k = 0; k < series.size(); ++k)
      series[k].y.push_back(100 * t[k].count[u][u] / std::max(1.0, t[k].row_total(i)));
  }
  PlotAxes axes{"windows named right, per class: " + e.split + " split", "", "%"};
  axes.y_min = 0, axes.y_max = 100, axes.width = 640;
  return svg_bar_chart(axes, cats, series);
}

/// "tc_drift 41 %, NI 27 %": where a condition's NF windows went, the two largest shares.
std::string nf_destinations(const ConditionBreakdown& b) {
  const ConfusionMatrix t = b.total();
  const double n = t.row_total(0);
  std::vector<std::pair<double, std::string>> shares;
  for (int k = 1; k <= kDiagnosisClasses; ++k)
    shares.emplace_back(
        t.count[0][static_cast<std::size_t>(k)] / std::max(1.0, n),
        k < kDiagnosisClasses ? kDiagnosisClassNames[static_cast<std::size_t>(k)] : "NI");
  std::sort(shares.rbegin(), shares.rend());
  std::string s;
  for (std::size_t k = 0; k < 2; ++k)
    if (shares[k].first >= 0.005)
      s += fmt::format("{}{} {:.1f} %", s.empty() ? "" : ", ", shares[k].second,
                       100 * shares[k].first);
  return s.empty() ? "&mdash;" : s;
}

std::string inputs_outside(const ConditionBreakdown& b) {
  std::vector<std::pair<double, std::string>> v;
  for (const auto& [name, share] : b.inputs_outside)
    if (share >= 0.05) v.emplace_back(share, name);
  std::sort(v.rbegin(), v.rend());
  std::string s = fmt::format("{:.0f} %", 100 * b.outside_training_range);
  for (std::size_t k = 0; k < v.size(); ++k)
    s += fmt::format("{}{} {:.0f} %", k ? ", " : ": ", html_escape(v[k].second), 100 * v[k].first);
  return s;
}

/// Per test condition, both pipelines: the metrics, where the NF windows went, and which inputs
/// left the training range (the extrapolation a split asks of the networks).
std::string condition_table(const ExperimentResult& e) {
  std::string s =
      "<table><tr><th rowspan=\"2\">test condition</th><th colspan=\"4\">data-driven</th>"
      "<th colspan=\"4\">hybrid</th><th colspan=\"4\">committees: FP, NI</th>"
      "<th colspan=\"2\">NF windows called a fault or NI</th>"
      "<th colspan=\"2\">windows with an input outside the training range</th></tr><tr>";
  for (int p = 0; p < 2; ++p)
    for (const char* m : {"FP", "FN", "MC", "NI"}) s += fmt::format("<th>{}</th>", m);
  s += "<th>data-driven FP</th><th>NI</th><th>hybrid FP</th><th>NI</th>";
  s += "<th>data-driven</th><th>hybrid</th><th>data-driven</th><th>hybrid</th></tr>";
  for (std::size_t k = 0; k < e.data_driven.per_condition.size(); ++k) {
    const ConditionBreakdown& a = e.data_driven.per_condition[k];
    const ConditionBreakdown& b = e.hybrid.per_condition[k];
    s += fmt::format("<tr><td>{}</td>", html_escape(a.condition));
    for (const ConditionBreakdown* x : {&a, &b}) {
      auto m = network_spreads(x->per_network);
      for (const char* name : kMetricNames)
        s += fmt::format("<td>{:.2f} %</td>", 100 * m[name].mean);
    }
    for (const ConditionBreakdown* x : {&a, &b}) {
      const DiagnosisMetrics m = diagnosis_metrics(x->committee);
      s += fmt::format("<td>{:.2f} %</td><td>{:.2f} %</td>", 100 * m.fp, 100 * m.ni);
    }
    s += fmt::format(
        "<td>{}</td><td>{}</td><td style=\"text-align:left\">{}</td>"
        "<td style=\"text-align:left\">{}</td></tr>",
        nf_destinations(a), nf_destinations(b), inputs_outside(a), inputs_outside(b));
  }
  return s + "</table>";
}

std::string sweep_plots(const StudyResult& r) {
  std::string s;
  const std::map<std::string, std::string> units = {{"tc_bias", "bias [fraction of peak-to-peak]"},
                                                    {"tc_drift", "drift [degF/s]"},
                                                    {"accel_z_scaling", "scaling factor"}};
  std::map<std::string, std::vector<const ExperimentResult*>> by_fault;
  for (const auto& e : r.sweeps) by_fault[e.sweep_fault].push_back(&e);
  for (const auto& [fault, points] : by_fault) {
    s += fmt::format("<h3>{}</h3><div class=\"row\">", html_escape(fault));
    // per point: both pipelines' figures, networks alone then committees, computed once
    std::vector<std::array<std::map<std::string, Ranged>, 4>> figures;
    for (const ExperimentResult* e : points) {
      std::array<std::map<std::string, Ranged>, 4>& f = figures.emplace_back();
      for (const auto& [k, v] : e->data_driven.metrics(fault)) f[0][k] = ranged(v);
      for (const auto& [k, v] : e->hybrid.metrics(fault)) f[1][k] = ranged(v);
      for (const auto& [k, v] : e->data_driven.committee_metrics(fault)) f[2][k] = ranged(v);
      for (const auto& [k, v] : e->hybrid.committee_metrics(fault)) f[3][k] = ranged(v);
    }
    for (const char* m : {"fp_i", "fn_i", "mc_i", "ni_i"}) {
      std::array<PlotSeries, 4> series = {
          PlotSeries{"data-driven", {}, {}, {}, {}, kDataDrivenColor},
          PlotSeries{"hybrid", {}, {}, {}, {}, kHybridColor},
          PlotSeries{"data-driven committee", {}, {}, {}, {}, kDataDrivenColor, true},
          PlotSeries{"hybrid committee", {}, {}, {}, {}, kHybridColor, true}};
      for (std::size_t p = 0; p < points.size(); ++p)
        for (std::size_t k = 0; k < series.size(); ++k) {
          const Ranged& v = figures[p][k].at(m);
          series[k].x.push_back(points[p]->level);
          series[k].y.push_back(v.value);
          if (k < 2) {  // the committees' bootstrap bands would hide the curves
            series[k].lo.push_back(shown_bound(v.lo));
            series[k].hi.push_back(shown_bound(v.hi));
          }
        }
      std::string name = std::string(m).substr(0, 2);
      for (char& c : name) c = static_cast<char>(std::toupper(c));
      PlotAxes axes{name + " of " + fault, units.at(fault), "rate"};
      axes.y_min = 0, axes.width = 300, axes.height = 220;
      axes.log_x = fault == "tc_drift";
      s += svg_line_plot(axes, {series.begin(), series.end()});
    }
    s += "</div>";
  }
  return s;
}

// The model-quality axis of one split: per model (by its held-out fit), the hybrid committee's
// figures against the data-driven committee's (which does not use the model).
std::string model_quality(const StudyResult& r, std::size_t split) {
  const std::string stand = r.splits.at(split).test_stand(r.config);
  std::vector<const ModelQuality*> models;
  for (const ModelQuality& q : r.models) models.push_back(&q);
  std::sort(models.begin(), models.end(), [&](const ModelQuality* a, const ModelQuality* b) {
    return a->fit_percent.at(stand) < b->fit_percent.at(stand);
  });
  const std::string name = models.front()->splits.at(split).split;
  std::string table = fmt::format(
      "<h3>Split {}</h3><table><tr><th>model</th><th>speed fit %</th><th>pipeline</th>"
      "<th>FP</th><th>FN</th><th>MC</th><th>NI</th></tr>",
      html_escape(name));
  std::string plots = "<div class=\"row\">";
  for (const char* m : kMetricNames) {
    // short names: the legend must fit a 300 px plot (the caption says they are committees)
    PlotSeries hy{"hybrid", {}, {}, {}, {}, kHybridColor};
    PlotSeries dd{"data-driven", {}, {}, {}, {}, kDataDrivenColor, true};
    for (const ModelQuality* q : models) {
      const BootstrapFigure h = q->splits.at(split).hybrid.committee_metrics().at(m);
      const BootstrapFigure d = q->splits.at(split).data_driven.committee_metrics().at(m);
      hy.x.push_back(q->fit_percent.at(stand)), hy.y.push_back(h.value);
      hy.lo.push_back(h.lo), hy.hi.push_back(h.hi);
      dd.x.push_back(q->fit_percent.at(stand)), dd.y.push_back(d.value);
    }
    std::string upper = m;
    for (char& c : upper) c = static_cast<char>(std::toupper(c));
    PlotAxes axes{upper + ", split " + name, "model's speed fit over 0.1 s [%]", "rate"};
    axes.y_min = 0, axes.width = 300, axes.height = 220;
    plots += svg_line_plot(axes, {hy, dd});
  }
  for (const ModelQuality* q : models)
    for (const PipelineResult* p :
         {&q->splits.at(split).hybrid, &q->splits.at(split).data_driven}) {
      table +=
          fmt::format("<tr><td>{}</td><td>{:.2f}</td><td>{}</td>", html_escape(q->model),
                      q->fit_percent.at(stand), p->pipeline == "hybrid" ? "hybrid" : "data-driven");
      for (const char* m : kMetricNames)
        table += "<td>" + percent(p->committee_metrics().at(m)) + "</td>";
      table += "</tr>";
    }
  return table + "</table>" + plots + "</div>";
}

}  // namespace

std::string study_report_html(const StudyResult& r) {
  std::string s =
      "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>emadiag study: "
      "hybrid vs data-driven</title><style>body{font-family:sans-serif;max-width:1400px;margin:"
      "1em auto;color:#222}table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid "
      "#ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}.ci{color:#888;font-size:0.85"
      "em}.row{display:flex;flex-wrap:wrap;gap:8px}.verdict{background:#f7f7e8;padding:6px}"
      "</style></head><body><h1>Hybrid vs data-driven EMA diagnosis</h1>";
  const StudyConfig& c = r.config;
  s += fmt::format(
      "<p>{} conditions x 7 cases, {} s runs with the fault from {} s; {} networks of 9 tansig "
      "&rarr; 5 logsig &rarr; 7 logsig per ensemble, {} RPROP epochs, decision threshold {}; "
      "study seed {}. Identified model: {}.</p>",
      c.conditions.size(), c.duration_s, c.onset_s, c.networks, c.epochs, c.threshold, c.seed,
      html_escape(r.identification));
  s += fmt::format("<p>Runs from the stand <b>{}</b>{}{}.</p>", html_escape(c.stand),
                   c.test_stands.empty() ? ""
                                         : html_escape(fmt::format("; the stand split tests on {}",
                                                                   fmt::join(c.test_stands, ", "))),
                   c.effects.empty() ? ""
                                     : html_escape(fmt::format("; in every stand's truth: {}",
                                                               fmt::join(c.effects, ", "))));
  if (!c.leave_out.empty())
    s += fmt::format("<p class=\"verdict\">Ablation: {} left out of both pipelines.</p>",
                     html_escape(fmt::format("{}", fmt::join(c.leave_out, ", "))));
  std::string timing;
  for (const auto& [k, v] : r.seconds) timing += fmt::format("{} {:.1f} s; ", k, v);
  const std::size_t experiments = r.splits.size() + r.sweeps.size();
  const std::string resumed =
      r.conditions_cached + r.experiments_cached == 0
          ? ""
          : fmt::format(
                " This run resumed: {} of {} conditions' data and {} of {} experiments were "
                "read from the cache, so its times are not the study's.",
                r.conditions_cached, c.conditions.size(), r.experiments_cached, experiments);
  s += fmt::format("<p>Wall time: {}peak memory {:.0f} MB.{}</p>", timing, r.peak_memory_mb,
                   resumed);
  s += fmt::format(
      "<p>Two readings of an ensemble. <b>Networks deciding alone</b>: each network's figures, "
      "then their mean, standard deviation and Student-t 95 % interval over the {} networks (the "
      "papers' &ldquo;30 ANNs were trained and tested &hellip; and the results averaged&rdquo;; "
      "summary.json's flat fp, fn, mc, ni). <b>The ensemble's committee</b>: one decision per "
      "window, the same threshold rule on the mean of the networks' outputs, which is how a "
      "deployed ensemble decides; its interval is the central 95 % over {} committees of "
      "networks drawn with replacement from the ensemble.</p>",
      c.networks, kCommitteeResamples);
  for (const auto& e : r.splits) {
    s += fmt::format("<h2>Split: {}</h2>", html_escape(e.split));
    s += verdict(e) + metrics_table(e);
    s += "<div class=\"row\">" + metric_bars(e) + class_rates(e) + "</div>";
    const auto networks = static_cast<double>(e.data_driven.per_network.size());
    s += "<div class=\"row\">" +
         confusion(e.data_driven.total(), networks,
                   "data-driven: " + e.split + ", windows per network") +
         confusion(e.hybrid.total(), networks, "hybrid: " + e.split + ", windows per network") +
         "</div><div class=\"row\">" +
         confusion(e.data_driven.committee.confusion, 1, "data-driven committee: " + e.split) +
         confusion(e.hybrid.committee.confusion, 1, "hybrid committee: " + e.split) + "</div>";
    s += "<h3>By test condition</h3><p>Means over the networks. An input outside the training "
         "range (below its smallest or above its largest training value) is where a network "
         "extrapolates: the inputs listed are those outside in at least 5 % of the windows.</p>" +
         condition_table(e);
  }
  if (r.models.size() > 1) {
    s += "<h2>Model quality</h2><p>The hybrid pipeline on each model of the configuration, "
         "against the model's misfit: its fit of the speed predicted over 0.1 s on the split's "
         "test stand, nominal runs held out from its identification. Committees' figures with "
         "their 95 % bootstrap "
         "intervals (the band); the data-driven pipeline (dashed) does not use the model.</p>";
    for (std::size_t k = 0; k < r.splits.size(); ++k) s += model_quality(r, k);
  }
  if (!r.sweeps.empty()) {
    s += "<h2>Sensitivity sweeps (Balaban et al., sensor faults, Table 6)</h2><p>Each point "
         "retrains both pipelines "
         "with the swept fault at that level in training and test data; rates of the swept fault "
         "f<sub>i</sub> as Balaban et al. define them (FP: f<sub>i</sub> named when there is no "
         "fault; "
         "FN: no fault named when f<sub>i</sub> is present; MC: a component fault for "
         "f<sub>i</sub> or f<sub>i</sub> for a component fault; NI: f<sub>i</sub> present, no "
         "single class), with 95 % intervals over the networks; dashed, the ensembles' committees."
         "</p>";
    s += sweep_plots(r);
  }
  return s + "</body></html>\n";
}

}  // namespace emadiag
