#include "workbench/workbench_report.h"

#include <fmt/format.h>

#include <cmath>

#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/io/output_directory.h"
#include "lib/report/svg_plot.h"

namespace emadiag {
namespace {

/// The whole series in at most `n` buckets of consecutive samples: each bucket's mean as the line,
/// its minimum and maximum as the band, so that a spike anywhere in the record stays visible; x
/// the bucket's first time (`at`, one per sample) or index (`at` empty).
PlotSeries envelope(std::string name, const std::vector<double>& y, std::size_t n,
                    const std::vector<double>& at, std::string color, bool dashed = false) {
  EMADIAG_CHECK(at.empty() || at.size() == y.size(), "a time per sample");
  PlotSeries s{std::move(name), {}, {}, {}, {}, std::move(color), dashed};
  const std::size_t size = std::max<std::size_t>(1, (y.size() + n - 1) / n);
  for (std::size_t k = 0; k < y.size(); k += size) {
    const std::size_t end = std::min(y.size(), k + size);
    double sum = 0, lo = y[k], hi = y[k];
    for (std::size_t j = k; j < end; ++j)
      sum += y[j], lo = std::min(lo, y[j]), hi = std::max(hi, y[j]);
    s.x.push_back(at.empty() ? static_cast<double>(k) : at[k]);
    s.y.push_back(sum / static_cast<double>(end - k));
    s.lo.push_back(lo), s.hi.push_back(hi);
  }
  return s;
}

/// "name [unit]" for an axis (the unit's suffix as the recording CSV writes it; um as µm).
std::string with_unit(const std::string& name, std::string unit) {
  if (unit == "um") unit = "\u00b5m";
  return unit.empty() || unit == "-" ? name : fmt::format("{} [{}]", name, unit);
}

/// The times of a channel's rows [s] when they all come from one recording (several recordings
/// each start at 0 s: then empty, and the plots count rows).
std::vector<double> channel_times(const ModelFit& fit, const std::string& channel) {
  std::vector<double> t;
  for (const ResidualRow& row : fit.rows) {
    if (row.channel != channel) continue;
    if (row.recording != 0) return {};
    t.push_back(row.time_s);
  }
  return t;
}

std::string channel_plots(const Comparison& c) {
  std::string s = "<div class=\"row\">";
  std::vector<std::pair<std::string, const std::pair<std::vector<double>, std::vector<double>>*>>
      plots;
  for (const auto& [name, yy] : c.fit.channels) plots.emplace_back(name, &yy);
  if (c.kinematic) plots.emplace_back(c.kinematic->channel, &c.kinematic_position);
  for (const auto& [name, p] : plots) {
    const auto& yy = *p;
    std::vector<double> t = channel_times(c.fit, name);
    if (t.size() != yy.first.size()) t.clear();  // the kinematic parity has rows of its own
    std::string unit;
    for (const ChannelComparison& ch : c.channels)
      if (ch.channel == name) unit = ch.unit;
    if (c.kinematic && name == c.kinematic->channel) unit = c.kinematic->unit;
    // the whole record, each bucket's mean with its range as the band
    const std::string x_label = t.empty() ? "row" : "time [s]";
    PlotAxes a{"measured vs model: " + name, x_label, with_unit(name, unit)};
    s += svg_line_plot(a, {envelope("measured", yy.first, 400, t, "#444"),
                           envelope("model", yy.second, 400, t, "#d62728", true)});
    std::vector<double> res;
    for (std::size_t k = 0; k < yy.first.size(); ++k) res.push_back(yy.second[k] - yy.first[k]);
    PlotAxes b{"residual (model - measured): " + name, x_label, with_unit(name, unit)};
    s += svg_line_plot(b, {envelope("residual", res, 600, t, "#1f77b4")});
  }
  return s + "</div>";
}

// The fit figure of one channel row: one-step, or over the horizon ("-" where not computed).
std::string fit_cell(const ChannelComparison* ch, bool horizon) {
  if (!ch) return "<td>-</td>";
  const double f = horizon ? ch->horizon_fit_percent : ch->fit_percent;
  return fmt::format("<td>{}</td>", horizon && !std::isfinite(f) ? "-" : fit_text(f));
}

// A sentence for each channel whose fit % says little: undefined (the measurement never changes)
// or below 0, where the error is larger than the measurement's own spread about its mean (a
// temperature that hardly moves on a warm stand): judge those by the RMSE.
std::string fit_notes(const std::vector<const ChannelComparison*>& rows) {
  std::string s;
  for (const ChannelComparison* ch : rows)
    if (!std::isfinite(ch->fit_percent))
      s += fmt::format(
          "<p>{}: no fit %: the measurement does not change (a stuck sensor, or a "
          "constant given for it).</p>",
          html_escape(ch->channel));
    else if (ch->fit_percent < 0)
      s += fmt::format(
          "<p>{}: a fit below 0 % means the error ({:.3g} {} RMS) is larger than the "
          "measurement's own spread about its mean, as on a channel that hardly moves; judge it "
          "by the RMSE and the whiteness, not the fit %.</p>",
          html_escape(ch->channel), ch->rmse, html_escape(ch->unit));
  return s;
}

std::string fit_table(const Comparison& now, const Comparison* before) {
  const bool horizon = now.horizon_s > 0;
  const std::string over = fmt::format("fit % over {:g} s", now.horizon_s);
  std::string s = "<table><tr><th>channel</th>";
  if (before) s += "<th>fit % before</th>";
  s += "<th>fit %</th>";
  if (horizon && before) s += "<th>" + over + " before</th>";
  if (horizon) s += "<th>" + over + "</th>";
  s += "<th>RMSE</th><th>unit</th><th>residual</th></tr>";
  std::vector<const ChannelComparison*> rows, before_rows;
  for (const ChannelComparison& ch : now.channels) rows.push_back(&ch);
  if (now.kinematic) rows.push_back(&*now.kinematic);
  if (before) {
    for (const ChannelComparison& ch : before->channels) before_rows.push_back(&ch);
    if (before->kinematic) before_rows.push_back(&*before->kinematic);
  }
  for (const ChannelComparison* row : rows) {
    const ChannelComparison& ch = *row;
    const ChannelComparison* was = nullptr;
    for (const ChannelComparison* b : before_rows)
      if (b->channel == ch.channel) was = b;
    s += fmt::format("<tr><td>{}</td>", html_escape(ch.channel));
    if (before) s += fit_cell(was, false);
    s += fit_cell(&ch, false);
    if (horizon && before) s += fit_cell(was, true);
    if (horizon) s += fit_cell(&ch, true);
    s += fmt::format(
        "<td>{:.4g}</td><td>{}</td><td>{}</td></tr>", ch.rmse, html_escape(ch.unit),
        ch.white ? "white"
                 : fmt::format("not white ({:.0f} % of lags outside)", 100 * ch.outside_fraction));
  }
  return s + "</table>" + fit_notes(rows);
}

// The speed residual by regime, one chart of `value` (the bins' RMS or mean), the previous
// model's beside.
std::string regime_chart(const Comparison& now, const Comparison* before, PlotAxes axes,
                         double RegimeBin::*value) {
  std::vector<std::string> cats;
  PlotSeries a{"now", {}, {}, {}, {}, "#d62728"};
  PlotSeries b{"before", {}, {}, {}, {}, "#7f7f7f"};
  for (const RegimeBin& r : now.regimes) {
    cats.push_back(r.bin);
    a.y.push_back(r.*value);
    if (before)
      for (const RegimeBin& q : before->regimes)
        if (q.regime == r.regime && q.bin == r.bin) b.y.push_back(q.*value);
  }
  axes.width = std::max<int>(640, 56 * static_cast<int>(cats.size()));
  std::vector<PlotSeries> series = {a};
  if (before) series.push_back(b);
  return svg_bar_chart(axes, cats, series);
}

// RMS and mean side by side: a missing Coulomb friction is a mean of opposite sign for each
// direction of motion, which the RMS alone hides.
std::string regime_plot(const Comparison& now, const Comparison* before) {
  PlotAxes rms{"speed residual RMS by regime (1 = noise)", "", "RMS"};
  rms.y_min = 0;
  const PlotAxes mean{"speed residual mean by regime (bias; 0 = none)", "", "mean"};
  return regime_chart(now, before, rms, &RegimeBin::rms) +
         regime_chart(now, before, mean, &RegimeBin::mean);
}

std::string time_plot(const Comparison& now, const Comparison* before) {
  PlotSeries a{"now", {}, {}, {}, {}, "#d62728"};
  PlotSeries b{"before", {}, {}, {}, {}, "#7f7f7f", true};
  for (const ResidualWindow& w : now.over_time) a.x.push_back(w.start_s), a.y.push_back(w.rms);
  if (before)
    for (const ResidualWindow& w : before->over_time)
      b.x.push_back(w.start_s), b.y.push_back(w.rms);
  PlotAxes axes{"speed residual RMS per window, over time", "time [s]", "RMS"};
  axes.y_min = 0, axes.width = 640;
  std::vector<PlotSeries> series = {a};
  if (before) series.push_back(b);
  return svg_line_plot(axes, series);
}

// The kinematic parity's residual, the previous model's overlaid: where a play shows.
std::string kinematic_plot(const Comparison& now, const Comparison* before) {
  if (!now.kinematic) return "";
  const auto residual = [](const Comparison& c, const std::string& name, const std::string& color,
                           bool dashed) {
    std::vector<double> res;
    const auto& [y, yhat] = c.kinematic_position;
    for (std::size_t k = 0; k < y.size(); ++k) res.push_back(1e6 * (yhat[k] - y[k]));
    return envelope(name, res, 800, {}, color, dashed);
  };
  std::vector<PlotSeries> series = {residual(now, "now", "#d62728", false)};
  if (before && before->kinematic) series.push_back(residual(*before, "before", "#7f7f7f", true));
  PlotAxes axes{"kinematic parity residual (rod vs integrated speed through the play)", "row",
                with_unit("residual", "um")};
  axes.width = 640;
  return svg_line_plot(axes, series);
}

std::string ranking(const Explanation& x) {
  std::vector<std::string> cats;
  PlotSeries s{"screen chi2", {}, {}, {}, {}, "#1f77b4"};
  std::string table =
      "<table><tr><th>effect</th><th>screen chi2</th><th>dBIC</th><th>explained"
      "</th><th>evidence</th></tr>";
  for (const CandidateEffect& c : x.candidates) {
    cats.push_back(c.effect);
    s.y.push_back(std::log10(1.0 + c.score));
    table += fmt::format(
        "<tr><td>{}</td><td>{:.1f}</td><td>{}</td><td>{}</td><td style=\"text-"
        "align:left\">{}</td></tr>",
        c.effect, c.score, c.refitted ? fmt::format("{:+.1f}", c.delta_bic) : "-",
        c.refitted ? fmt::format("{:.2f} %", 100 * c.explained_fraction) : "-",
        html_escape(c.evidence));
  }
  PlotAxes axes{"candidate effects: screen score", "", "log10(1 + chi2)"};
  axes.y_min = 0, axes.width = 720;
  return fmt::format("<p class=\"verdict\">{}</p>", html_escape(x.verdict)) +
         svg_bar_chart(axes, cats, {s}) + table + "</table>";
}

}  // namespace

void write_workbench_report(const WorkbenchReport& r, const std::string& dir) {
  create_output_directory("--report", dir);
  std::string s =
      "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
      html_escape(r.title) +
      "</title><style>body{font-family:sans-serif;max-width:1400px;margin:1em auto}table{border-"
      "collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}.row{"
      "display:flex;flex-wrap:wrap;gap:8px}.verdict{background:#f7f7e8;padding:6px}</style>"
      "</head><body><h1>" +
      html_escape(r.title) + "</h1>";
  s += "<h2>Fit per channel</h2>" + fit_table(*r.now, r.before);
  if (r.explanation) s += "<h2>Which effect is missing</h2>" + ranking(*r.explanation);
  s += "<h2>Where it fails</h2><div class=\"row\">" + regime_plot(*r.now, r.before) +
       time_plot(*r.now, r.before) + kinematic_plot(*r.now, r.before) +
       "</div><table><tr><th>worst window</th><th>RMS</th><th>what "
       "the actuator was doing</th></tr>";
  for (const ResidualWindow& w : r.now->worst)
    s += fmt::format(
        "<tr><td>{:.1f}-{:.1f} s</td><td>{:.3f}</td><td style=\"text-align:left\">{}"
        "</td></tr>",
        w.start_s, w.end_s, w.rms, html_escape(w.doing));
  s += "</table><h2>Measured vs model</h2><p>The whole record in 400 parts (600 for the "
       "residuals): the line is each part's mean, the band its range, so a spike anywhere "
       "shows.</p>" +
       channel_plots(*r.now);
  write_file_atomically(dir + "/report.html", s + "</body></html>\n");
}

}  // namespace emadiag
