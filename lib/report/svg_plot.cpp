#include "lib/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace emadiag {
namespace {

constexpr double kCharWidth = 6.2;  // px, an average glyph of the 11 px sans-serif font
constexpr std::size_t kMostMarkers = 60;

struct Frame {
  double x0, x1, y0, y1;  // the data range shown
  int w, h;
  int left = 56, right = 20, top = 44, bottom = 40;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (w - left - right); }
  double py(double y) const { return h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom); }
};

std::string number(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1000 || a < 0.01) return fmt::format("{:.2g}", v);
  return fmt::format("{:.3g}", v);
}

// 1, 2 or 5 times a power of ten, near span / target.
double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / magnitude;
  return (r < 1.5 ? 1.0 : r < 3.0 ? 2.0 : r < 7.0 ? 5.0 : 10.0) * magnitude;
}

std::string tick_label(double v, double step, double largest) {
  if (std::abs(v) < 1e-9 * step) return "0";
  const int step_exponent = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  if (largest >= 1e5 || largest < 1e-3) {
    const int digits =
        std::max(0, static_cast<int>(std::floor(std::log10(largest))) - step_exponent);
    return fmt::format("{:.{}e}", v, digits);
  }
  return fmt::format("{:.{}f}", v, std::max(0, -step_exponent));
}

enum class XTicks { kLinear, kLog, kNone };

/// Axes, ticks (y: `y_ticks`, spanning the frame), labels and title of a frame.
std::string axes_svg(const Frame& f, const PlotAxes& a, const AxisTicks& y_ticks, XTicks x_ticks) {
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"11\">"
      "<title>{2}</title><rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>"
      "<text x=\"{3}\" y=\"16\" text-anchor=\"middle\" font-weight=\"bold\">{2}</text>",
      f.w, f.h, html_escape(a.title), f.w / 2);
  const double yb = f.py(f.y0), yt = f.py(f.y1), xl = f.px(f.x0), xr = f.px(f.x1);
  s += fmt::format("<path d=\"M{:.1f},{:.1f}V{:.1f}H{:.1f}\" stroke=\"#333\" fill=\"none\"/>", xl,
                   yt, yb, xr);
  for (std::size_t k = 0; k < y_ticks.values.size(); ++k) {
    const double y = f.py(y_ticks.values[k]);
    s += fmt::format(
        "<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>",
        xl, xr, y, y, xl - 4, y + 4, y_ticks.labels[k]);
  }
  const auto x_tick = [&](double u, const std::string& label) {
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>", f.px(u),
                     yb + 14, label);
  };
  if (x_ticks == XTicks::kLog) {
    // 1, 2 and 5 times each power of ten inside the range; the powers alone when that is many
    std::vector<double> at;
    for (const double m : {1.0, 2.0, 5.0})
      for (int e = static_cast<int>(std::floor(f.x0)) - 1; e <= static_cast<int>(std::ceil(f.x1));
           ++e)
        if (const double u = std::log10(m) + e; u >= f.x0 - 1e-9 && u <= f.x1 + 1e-9)
          if (m == 1.0 || f.x1 - f.x0 < 2.5) at.push_back(u);
    for (double u : at) x_tick(u, number(std::pow(10.0, u)));
  } else if (x_ticks == XTicks::kLinear) {
    const AxisTicks t = axis_ticks(f.x0, f.x1);
    const double slack = 1e-9 * (f.x1 - f.x0);
    for (std::size_t k = 0; k < t.values.size(); ++k)
      if (t.values[k] >= f.x0 - slack && t.values[k] <= f.x1 + slack)
        x_tick(t.values[k], t.labels[k]);
  }
  s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>", (xl + xr) / 2,
                   f.h - 6, html_escape(a.x_label));
  s += fmt::format(
      "<text transform=\"translate(12,{:.1f}) rotate(-90)\" text-anchor=\"middle\">{}"
      "</text>",
      (yt + yb) / 2, html_escape(a.y_label));
  return s;
}

// The y ticks around the series' values (and bands), from a.y_min / to at least a.y_max when set.
AxisTicks y_ticks_of(const PlotAxes& a, const std::vector<PlotSeries>& series, bool from_zero) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.y.size(); ++k) {
      for (double v :
           {s.y[k], k < s.lo.size() ? s.lo[k] : s.y[k], k < s.hi.size() ? s.hi[k] : s.y[k]})
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (std::isfinite(a.y_min)) lo = a.y_min;
  if (std::isfinite(a.y_max)) hi = std::max(a.y_max, hi);
  if (from_zero) lo = std::min(lo, 0.0);
  if (hi <= lo) hi = lo + (lo == 0 ? 1.0 : 1e-3 * std::abs(lo));
  return axis_ticks(lo, hi);
}

// Room left of the plot for the y label and the widest tick label.
int left_margin(const AxisTicks& y) {
  std::size_t widest = 0;
  for (const std::string& l : y.labels) widest = std::max(widest, l.size());
  return std::max(56, static_cast<int>(std::ceil(24 + kCharWidth * static_cast<double>(widest))));
}

// The series' names in a row between the title and the plot.
std::string legend(const std::vector<PlotSeries>& series, const Frame& f) {
  std::string s;
  double x = f.left + 8;
  for (const auto& p : series) {
    s += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\"/>"
        "<text x=\"{:.1f}\" y=\"{}\">{}</text>",
        x, f.top - 16, p.color, x + 13, f.top - 7, html_escape(p.name));
    x += 24 + kCharWidth * static_cast<double>(p.name.size());
  }
  return s;
}

}  // namespace

AxisTicks axis_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi - lo)) lo = 0.0, hi = 1.0;  // nothing to scale by
  if (!(hi > lo)) hi = lo + 1.0;
  const double step = nice_step(hi - lo, target);
  const double first = std::floor(lo / step + 1e-9) * step,
               last = std::ceil(hi / step - 1e-9) * step;
  const long n = std::lround((last - first) / step);
  const double largest = std::max(std::abs(first), std::abs(last));
  AxisTicks t;
  for (long k = 0; k <= n; ++k) {
    const double v = first + static_cast<double>(k) * step;
    t.values.push_back(v);
    t.labels.push_back(tick_label(v, step, largest));
  }
  return t;
}

std::string html_escape(const std::string& t) {
  std::string o;
  for (char c : t) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string svg_line_plot(const PlotAxes& a, const std::vector<PlotSeries>& series) {
  double x0 = INFINITY, x1 = -INFINITY;
  const auto tx = [&](double x) { return a.log_x ? std::log10(std::max(x, 1e-300)) : x; };
  for (const auto& s : series)
    for (double x : s.x)
      if (std::isfinite(tx(x))) x0 = std::min(x0, tx(x)), x1 = std::max(x1, tx(x));
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (x1 <= x0) x1 = x0 + 1;
  const AxisTicks yt = y_ticks_of(a, series, false);
  Frame f{x0, x1, yt.values.front(), yt.values.back(), a.width, a.height + 16};
  f.left = left_margin(yt);
  std::string s = axes_svg(f, a, yt, a.log_x ? XTicks::kLog : XTicks::kLinear);
  const auto clip = [&](double y) { return std::clamp(y, f.y0, f.y1); };
  for (const auto& p : series) {
    if (!p.lo.empty() && p.lo.size() == p.y.size()) {
      std::string band = "M";
      for (std::size_t k = 0; k < p.x.size(); ++k)
        band += fmt::format("{:.1f},{:.1f} ", f.px(tx(p.x[k])), f.py(clip(p.hi[k])));
      for (std::size_t k = p.x.size(); k-- > 0;)
        band += fmt::format("{:.1f},{:.1f} ", f.px(tx(p.x[k])), f.py(clip(p.lo[k])));
      s += fmt::format("<path d=\"{}Z\" fill=\"{}\" fill-opacity=\"0.15\" stroke=\"none\"/>", band,
                       p.color);
    }
    const std::size_t n = std::min(p.x.size(), p.y.size());
    const bool markers = std::count_if(p.y.begin(), p.y.begin() + static_cast<std::ptrdiff_t>(n),
                                       [](double v) { return std::isfinite(v); }) <=
                         static_cast<std::ptrdiff_t>(kMostMarkers);
    std::string path;
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(p.y[k])) continue;
      path +=
          fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : "L", f.px(tx(p.x[k])), f.py(p.y[k]));
      if (markers)
        s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.5\" fill=\"{}\"/>",
                         f.px(tx(p.x[k])), f.py(p.y[k]), p.color);
    }
    s += fmt::format(
        "<path class=\"series\" d=\"{}\" stroke=\"{}\" fill=\"none\" "
        "stroke-width=\"{}\"{}/>",
        path, p.color, markers ? "1.5" : "1", p.dashed ? " stroke-dasharray=\"4 3\"" : "");
  }
  return s + legend(series, f) + "</svg>";
}

std::string svg_bar_chart(const PlotAxes& a, const std::vector<std::string>& categories,
                          const std::vector<PlotSeries>& series) {
  const AxisTicks yt = y_ticks_of(a, series, true);
  const double n = std::max<double>(1.0, static_cast<double>(categories.size()));
  Frame f{0, n, yt.values.front(), yt.values.back(), a.width, a.height + 16};
  f.left = left_margin(yt);
  // Labels wider than a group are slanted (35 degrees), and the chart grows below to hold them.
  std::size_t longest = 0;
  for (const std::string& c : categories) longest = std::max(longest, c.size());
  const double group = (f.w - f.left - f.right) / n;
  const bool slanted = kCharWidth * static_cast<double>(longest) > 0.95 * group;
  if (slanted) {
    const double extent = kCharWidth * static_cast<double>(longest);
    const int extra = static_cast<int>(std::ceil(0.57 * extent + 10)) - (f.bottom - 26);
    f.bottom += std::max(0, extra);
    f.h += std::max(0, extra);
    const double first = categories.empty() ? 0.0 : kCharWidth * categories.front().size();
    f.left = std::max(f.left, static_cast<int>(std::ceil(0.82 * first - 0.5 * group + 8)));
  }
  std::string s = axes_svg(f, a, yt, XTicks::kNone);
  const auto clip = [&](double y) { return std::clamp(y, f.y0, f.y1); };
  const double width = f.px(1) - f.px(0), bar = 0.8 * width / std::max<double>(1, series.size());
  for (std::size_t c = 0; c < categories.size(); ++c) {
    const double gx = f.px(static_cast<double>(c)) + 0.1 * width, mid = gx + 0.4 * width;
    const double ly = f.py(f.y0) + 14;
    s += slanted ? fmt::format(
                       "<text x=\"{0:.1f}\" y=\"{1:.1f}\" text-anchor=\"end\" "
                       "transform=\"rotate(-35 {0:.1f} {1:.1f})\">{2}</text>",
                       mid + 3, ly - 4, html_escape(categories[c]))
                 : fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>",
                               mid, ly, html_escape(categories[c]));
    for (std::size_t k = 0; k < series.size(); ++k) {
      const PlotSeries& p = series[k];
      if (c >= p.y.size() || !std::isfinite(p.y[c])) continue;
      const double x = gx + bar * static_cast<double>(k), top = f.py(std::max(p.y[c], 0.0)),
                   base = f.py(std::min(p.y[c], 0.0));
      s += fmt::format(
          "<rect class=\"bar\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" "
          "height=\"{:.1f}\" fill=\"{}\"><title>{}: {}</title></rect>",
          x, top, bar * 0.9, std::max(0.5, base - top), p.color, html_escape(p.name),
          number(p.y[c]));
      if (c < p.lo.size() && c < p.hi.size())
        s += fmt::format(
            "<path d=\"M{0:.1f},{1:.1f}V{2:.1f}M{3:.1f},{1:.1f}H{4:.1f}M{3:.1f},"
            "{2:.1f}H{4:.1f}\" stroke=\"#222\"/>",
            x + bar * 0.45, f.py(clip(p.lo[c])), f.py(clip(p.hi[c])), x + bar * 0.25,
            x + bar * 0.65);
    }
  }
  return s + legend(series, f) + "</svg>";
}

std::string svg_heat_map(const std::string& title, const std::vector<std::string>& rows,
                         const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& v, int decimals) {
  const int cw = 88, ch = 22, left = 110, top = 44;
  const int w = left + cw * static_cast<int>(columns.size()) + 8;
  const int h = top + ch * static_cast<int>(rows.size()) + 8;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"heatmap\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"11\"><title>{2}</title>"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>"
      "<text x=\"4\" y=\"14\" font-weight=\"bold\">{2}</text>",
      w, h, html_escape(title));
  for (std::size_t j = 0; j < columns.size(); ++j)
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                     left + cw * static_cast<int>(j) + cw / 2, top - 6, html_escape(columns[j]));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    double total = 0;
    for (double x : v[i]) total += x;
    const int y = top + ch * static_cast<int>(i);
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>", left - 6, y + 15,
                     html_escape(rows[i]));
    for (std::size_t j = 0; j < columns.size() && j < v[i].size(); ++j) {
      const double share = total > 0 ? v[i][j] / total : 0.0;
      const int shade = static_cast<int>(std::lround(255 - 200 * share));
      const std::string fill =
          i == j ? fmt::format("rgb({0},{1},{0})", shade, std::min(255, shade + 40))
                 : fmt::format("rgb(255,{0},{0})", shade);
      s += fmt::format(
          "<rect class=\"cell\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" "
          "fill=\"{}\" stroke=\"#bbb\"/><text x=\"{}\" y=\"{}\" "
          "text-anchor=\"middle\">{:.{}f}</text>",
          left + cw * static_cast<int>(j), y, cw, ch, fill,
          left + cw * static_cast<int>(j) + cw / 2, y + 15, v[i][j], decimals);
    }
  }
  return s + "</svg>";
}

}  // namespace emadiag
