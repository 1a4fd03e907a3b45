// SVG line plots for the reports (postprocess/report/svg_plot.hpp).
#include "postprocess/report/svg_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>

namespace valvesim::postprocess {
namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Ticks are 1, 2 or 5 times a power of ten and cover the range.
TEST(SvgPlot, NiceTicks) {
  EXPECT_EQ(nice_ticks(0.0, 80.0), (std::vector<double>{0, 20, 40, 60, 80}));
  EXPECT_EQ(nice_ticks(0.0, 2.37), (std::vector<double>{0, 0.5, 1.0, 1.5, 2.0, 2.5}));
  const std::vector<double> t = nice_ticks(-0.013, 0.0071);
  EXPECT_LE(t.front(), -0.013);
  EXPECT_GE(t.back(), 0.0071);
  EXPECT_NEAR(t[1] - t[0], 0.005, 1e-15);
  const std::vector<double> flat = nice_ticks(3.0, 3.0);
  EXPECT_LE(flat.front(), 2.5);
  EXPECT_GE(flat.back(), 3.5);
  EXPECT_THROW(nice_ticks(0.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

// A plot of two series: one svg element, a path per series with its points mapped into the
// plotting area (the first point of a series starting at the axes' lower-left corner is at
// that corner), a NaN breaking the line into two subpaths, labels escaped, a legend.
TEST(SvgPlot, TwoSeriesWithAGap) {
  PlotSpec spec;
  spec.title = "GOA <TAV & BAV>";
  spec.x_label = "time [ms]";
  spec.y_label = "area [cm^2]";
  spec.series.push_back({"TAV", {0, 20, 40, 60, 80}, {0, 1.0, 2.0, 2.5, 2.5}, "#1f77b4"});
  spec.series.push_back({"BAV",
                         {0, 20, 40, 60, 80},
                         {0, 0.5, std::numeric_limits<double>::quiet_NaN(), 1.5, 1.6},
                         "#d62728"});
  const std::string svg = svg_line_plot(spec);
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
  EXPECT_EQ(count(svg, "<svg"), 1u);
  EXPECT_EQ(count(svg, "</svg>"), 1u);
  EXPECT_EQ(count(svg, "<path "), 2u);
  EXPECT_NE(svg.find("GOA &lt;TAV &amp; BAV&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<TAV"), std::string::npos);
  // Plotting area: x 64 .. 624, y 32 .. 312 (640 x 360); x ticks 0 .. 80, y 0 .. 2.5.
  EXPECT_NE(svg.find("d=\"M64.00,312.00 L204.00,200.00 "), std::string::npos);
  // The BAV line restarts after its NaN: M, L, then M again.
  const std::regex bav("d=\"M64\\.00,312\\.00 L204\\.00,256\\.00 M484\\.00,144\\.00 L624\\.00,");
  EXPECT_TRUE(std::regex_search(svg, bav));
  EXPECT_NE(svg.find(">TAV</text>"), std::string::npos);
  EXPECT_NE(svg.find(">BAV</text>"), std::string::npos);
  spec.series[0].y.pop_back();
  EXPECT_THROW(svg_line_plot(spec), std::invalid_argument);
  EXPECT_THROW(svg_line_plot(PlotSpec{}), std::invalid_argument);
}

}  // namespace
}  // namespace valvesim::postprocess
