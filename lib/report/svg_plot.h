#pragma once
// Inline SVG charts for self-contained HTML reports (no script, no fonts to fetch): line plots,
// grouped bar charts with error bars, and heat maps. Each returns one <svg> element.
#include <cmath>
#include <string>
#include <vector>

namespace emadiag {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  ///< optional band / error bars (same length as y, or empty)
  std::string color = "#1f77b4";
  bool dashed = false;
};

struct PlotAxes {
  std::string title, x_label, y_label;
  bool log_x = false;
  double y_min = NAN, y_max = NAN;  ///< NaN: from the data
  int width = 420, height = 260;
};

/// Axis ticks at 1, 2 or 5 times a power of ten, about `target` steps spanning [lo, hi]: the
/// first at or below lo, the last at or above hi; labels with just the digits the step needs to
/// tell neighbours apart (301.001, 301.002; 0, 2000, 4000), in exponent form beyond 1e5 or
/// under 1e-3.
struct AxisTicks {
  std::vector<double> values;
  std::vector<std::string> labels;
};
AxisTicks axis_ticks(double lo, double hi, int target = 4);

/// Lines (with markers where a series has at most 60 points; a shaded band where lo/hi are
/// given); the y axis extends to the ticks around the data, the x axis spans the data.
std::string svg_line_plot(const PlotAxes& axes, const std::vector<PlotSeries>& series);

/// Bars: one group per category, one bar per series (series[k].y[category]); lo/hi as error bars.
/// Category labels wider than their group are written slanted, and the chart grows to hold them.
std::string svg_bar_chart(const PlotAxes& axes, const std::vector<std::string>& categories,
                          const std::vector<PlotSeries>& series);

/// A matrix as coloured cells with their values printed (row-normalized shading).
std::string svg_heat_map(const std::string& title, const std::vector<std::string>& rows,
                         const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& values, int decimals = 0);

/// Escapes &, <, >, " for HTML text and attributes.
std::string html_escape(const std::string& text);

}  // namespace emadiag
