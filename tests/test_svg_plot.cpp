// The report's SVG charts: ticks at round numbers with the digits that tell them apart, markers
// only where they can be seen, category labels that do not run into each other, intervals kept
// inside the axes.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "lib/report/svg_plot.h"

namespace emadiag {
namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(SvgPlot, TicksAreRoundNumbersSpanningTheData) {
  const AxisTicks a = axis_ticks(0.0, 1.38);
  EXPECT_EQ(a.labels, (std::vector<std::string>{"0", "0.5", "1.0", "1.5"}));
  const AxisTicks b = axis_ticks(0.0, 9000.0);
  EXPECT_EQ(b.labels, (std::vector<std::string>{"0", "2000", "4000", "6000", "8000", "10000"}));
  // A temperature that moves by millikelvin: every label different, with three decimals.
  const AxisTicks c = axis_ticks(301.2871, 301.3032);
  EXPECT_EQ(c.labels.front(), "301.285");
  EXPECT_EQ(c.labels.back(), "301.305");
  for (std::size_t k = 1; k < c.labels.size(); ++k) EXPECT_NE(c.labels[k], c.labels[k - 1]);
  EXPECT_NEAR(c.values[1] - c.values[0], 0.005, 1e-12);
  // Micrometres in metres and a span across zero: exponent form, 0 written as 0.
  const AxisTicks d = axis_ticks(-2.2e-5, 2.1e-5);
  EXPECT_EQ(d.labels.front(), "-3e-05");
  EXPECT_EQ(d.labels.back(), "3e-05");
  EXPECT_EQ(std::count(d.labels.begin(), d.labels.end(), "0"), 1);
  EXPECT_LE(d.values.front(), -2.2e-5);
  EXPECT_GE(d.values.back(), 2.1e-5);
}

// A flat series and a range with no numbers in it still get a finite, readable axis.
TEST(SvgPlot, TicksOfNoRangeOrNoNumbersAreStillAFewTicks) {
  EXPECT_EQ(axis_ticks(5.0, 5.0).labels,
            (std::vector<std::string>{"5.0", "5.2", "5.4", "5.6", "5.8", "6.0"}));
  const std::vector<std::string> unit{"0", "0.2", "0.4", "0.6", "0.8", "1.0"};
  EXPECT_EQ(axis_ticks(NAN, 1.0).labels, unit);
  EXPECT_EQ(axis_ticks(-INFINITY, INFINITY).labels, unit);
}

TEST(SvgPlot, MarkersOnlyOnShortSeries) {
  PlotSeries few{"few", {}, {}, {}, {}, "#000"}, many{"many", {}, {}, {}, {}, "#000"};
  for (int k = 0; k < 30; ++k) few.x.push_back(k), few.y.push_back(k % 3);
  for (int k = 0; k < 3000; ++k) many.x.push_back(k), many.y.push_back(k % 7);
  EXPECT_EQ(count(svg_line_plot({"t", "x", "y"}, {few}), "<circle"), 30);
  EXPECT_EQ(count(svg_line_plot({"t", "x", "y"}, {many}), "<circle"), 0);
}

TEST(SvgPlot, LongCategoryLabelsAreSlantedAndTheChartGrowsForThem) {
  PlotSeries s{"now", {}, {1, 2, 3}, {}, {}, "#d62728"};
  const std::string short_labels = svg_bar_chart({"t", "", "RMS"}, {"FP", "FN", "MC"}, {s});
  EXPECT_EQ(count(short_labels, "rotate(-35"), 0);
  std::vector<std::string> long_names;
  for (int k = 0; k < 3; ++k) long_names.push_back("winding_resistance_temperature");
  PlotAxes narrow{"t", "", "RMS"};
  narrow.width = 300;
  const std::string slanted = svg_bar_chart(narrow, long_names, {s});
  EXPECT_EQ(count(slanted, "rotate(-35"), 3);
  const auto height = [](const std::string& svg) {
    std::smatch m;
    std::regex_search(svg, m, std::regex("height=\"([0-9]+)\""));
    return std::stoi(m[1]);
  };
  EXPECT_GT(height(slanted), height(short_labels) + 60);  // 30 characters at 35 degrees: ~107 px
}

TEST(SvgPlot, AnIntervalBeyondTheAxesIsDrawnToTheirEdge) {
  // A rate's interval from 5 networks can reach below 0; the axis starts at 0 (y_min) and the
  // error bar stops there instead of running through the labels.
  PlotSeries s{"dd", {}, {0.2, 0.5}, {-0.3, 0.1}, {0.7, 0.9}, "#1f77b4"};
  PlotAxes a{"t", "", "%"};
  a.y_min = 0;
  const std::string svg = svg_bar_chart(a, {"FP", "FN"}, {s});
  std::smatch axis, bar;
  ASSERT_TRUE(std::regex_search(svg, axis, std::regex("V([0-9.]+)H[0-9.]+\" stroke=\"#333\"")));
  ASSERT_TRUE(std::regex_search(
      svg, bar, std::regex("<path d=\"M[0-9.]+,([0-9.]+)V([0-9.]+)M[^\"]*\" stroke=\"#222\"")));
  EXPECT_NEAR(std::stod(bar[1]), std::stod(axis[1]), 0.05);  // the error bar's foot on the x axis
  EXPECT_LT(std::stod(bar[2]), std::stod(bar[1]));           // and its top above it
}

}  // namespace
}  // namespace emadiag
