#include "lib/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace emadiag {
namespace {

struct Frame {
  double x0, x1, y0, y1;  // data range
  int w, h;
  static constexpr int left = 56, right = 12, top = 28, bottom = 40;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (w - left - right); }
  double py(double y) const { return h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom); }
};

std::string number(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1000 || a < 0.01) return fmt::format("{:.2g}", v);
  return fmt::format("{:.3g}", v);
}

/// Axes, ticks, labels and title of a frame.
std::string axes_svg(const Frame& f, const PlotAxes& a, bool log_x) {
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"11\">"
      "<title>{2}</title><rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>"
      "<text x=\"{3}\" y=\"16\" text-anchor=\"middle\" font-weight=\"bold\">{2}</text>",
      f.w, f.h, html_escape(a.title), f.w / 2);
  const double yb = f.py(f.y0), yt = f.py(f.y1), xl = f.px(f.x0), xr = f.px(f.x1);
  s += fmt::format("<path d=\"M{:.1f},{:.1f}V{:.1f}H{:.1f}\" stroke=\"#333\" fill=\"none\"/>", xl,
                   yt, yb, xr);
  for (int k = 0; k <= 4; ++k) {
    const double v = f.y0 + (f.y1 - f.y0) * k / 4.0, y = f.py(v);
    s += fmt::format(
        "<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>",
        xl, xr, y, y, xl - 4, y + 4, number(v));
  }
  for (int k = 0; k <= 4; ++k) {
    const double u = f.x0 + (f.x1 - f.x0) * k / 4.0, x = f.px(u);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>", x, yb + 14,
                     number(log_x ? std::pow(10.0, u) : u));
  }
  s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>", (xl + xr) / 2,
                   f.h - 6, html_escape(a.x_label));
  s += fmt::format(
      "<text transform=\"translate(12,{:.1f}) rotate(-90)\" text-anchor=\"middle\">{}"
      "</text>",
      (yt + yb) / 2, html_escape(a.y_label));
  return s;
}

void y_range(const PlotAxes& a, const std::vector<PlotSeries>& series, double& lo, double& hi) {
  lo = INFINITY, hi = -INFINITY;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.y.size(); ++k) {
      for (double v :
           {s.y[k], k < s.lo.size() ? s.lo[k] : s.y[k], k < s.hi.size() ? s.hi[k] : s.y[k]})
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (std::isfinite(a.y_min)) lo = a.y_min;
  if (std::isfinite(a.y_max)) hi = std::max(a.y_max, hi);
  if (hi <= lo) hi = lo + 1;
}

std::string legend(const std::vector<PlotSeries>& series, const Frame& f) {
  std::string s;
  double x = f.left + 8;
  for (const auto& p : series) {
    s += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\"/>"
        "<text x=\"{:.1f}\" y=\"{}\">{}</text>",
        x, f.top - 2, p.color, x + 13, f.top + 7, html_escape(p.name));
    x += 24 + 6.5 * static_cast<double>(p.name.size());
  }
  return s;
}

}  // namespace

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
  double x0 = INFINITY, x1 = -INFINITY, y0, y1;
  const auto tx = [&](double x) { return a.log_x ? std::log10(std::max(x, 1e-300)) : x; };
  for (const auto& s : series)
    for (double x : s.x)
      if (std::isfinite(tx(x))) x0 = std::min(x0, tx(x)), x1 = std::max(x1, tx(x));
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (x1 <= x0) x1 = x0 + 1;
  y_range(a, series, y0, y1);
  const Frame f{x0, x1, y0, y1, a.width, a.height + 12};
  std::string s = axes_svg(f, a, a.log_x);
  for (const auto& p : series) {
    if (!p.lo.empty() && p.lo.size() == p.y.size()) {
      std::string band = "M";
      for (std::size_t k = 0; k < p.x.size(); ++k)
        band += fmt::format("{:.1f},{:.1f} ", f.px(tx(p.x[k])), f.py(p.hi[k]));
      for (std::size_t k = p.x.size(); k-- > 0;)
        band += fmt::format("{:.1f},{:.1f} ", f.px(tx(p.x[k])), f.py(p.lo[k]));
      s += fmt::format("<path d=\"{}Z\" fill=\"{}\" fill-opacity=\"0.15\" stroke=\"none\"/>", band,
                       p.color);
    }
    std::string path;
    for (std::size_t k = 0; k < p.x.size() && k < p.y.size(); ++k) {
      if (!std::isfinite(p.y[k])) continue;
      path +=
          fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : "L", f.px(tx(p.x[k])), f.py(p.y[k]));
      s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.5\" fill=\"{}\"/>",
                       f.px(tx(p.x[k])), f.py(p.y[k]), p.color);
    }
    s += fmt::format(
        "<path class=\"series\" d=\"{}\" stroke=\"{}\" fill=\"none\" "
        "stroke-width=\"1.5\"{}/>",
        path, p.color, p.dashed ? " stroke-dasharray=\"4 3\"" : "");
  }
  return s + legend(series, f) + "</svg>";
}

std::string svg_bar_chart(const PlotAxes& a, const std::vector<std::string>& categories,
                          const std::vector<PlotSeries>& series) {
  double y0, y1;
  y_range(a, series, y0, y1);
  y0 = std::min(y0, 0.0);
  const double n = static_cast<double>(categories.size());
  const Frame f{0, std::max(1.0, n), y0, y1, a.width, a.height + 12};
  PlotAxes no_x = a;
  std::string s = axes_svg(f, no_x, false);
  // category labels replace the numeric x ticks: cover those with white first
  s += fmt::format("<rect x=\"{}\" y=\"{:.1f}\" width=\"{}\" height=\"16\" fill=\"white\"/>", 0,
                   f.py(y0) + 2, f.w);
  const double group = (f.px(1) - f.px(0)), bar = 0.8 * group / std::max<double>(1, series.size());
  for (std::size_t c = 0; c < categories.size(); ++c) {
    const double gx = f.px(static_cast<double>(c)) + 0.1 * group;
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>",
                     gx + 0.4 * group, f.py(y0) + 14, html_escape(categories[c]));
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
            x + bar * 0.45, f.py(p.lo[c]), f.py(p.hi[c]), x + bar * 0.25, x + bar * 0.65);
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
