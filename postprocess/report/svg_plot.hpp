#pragma once
// valvesim::postprocess — self-contained SVG line plots for the HTML reports (issue 7: plots
// as inline SVG, no network): time series such as the orifice area or the jet velocity, one
// or more series with a legend, axes with "nice" ticks (1, 2 or 5 times a power of ten) and
// labels with their units. A NaN value breaks a series' line (a gap).
#include <string>
#include <vector>

namespace valvesim::postprocess {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  std::string colour = "#1f77b4";  ///< any SVG colour
};

struct PlotSpec {
  std::string title;
  std::string x_label, y_label;  ///< with units, e.g. "time [ms]"
  std::vector<PlotSeries> series;
  int width = 640, height = 360;  ///< pixels
  bool y_from_zero = true;        ///< include y = 0 in the range
};

/// Tick positions covering [lo, hi] with about `target` intervals of 1, 2 or 5 times a power
/// of ten; the first tick <= lo, the last >= hi. lo == hi gives a unit range about it.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

/// The plot as an `<svg>` element (UTF-8, no XML declaration, to inline in HTML). Throws
/// std::invalid_argument when a series' x and y differ in length or no series has a finite
/// point.
std::string svg_line_plot(const PlotSpec& spec);

struct BoxGroup {
  std::string label;           ///< e.g. "BAV (n = 3)"
  std::vector<double> values;  ///< one per patient; NaNs are left out
  std::string colour = "#1f77b4";
};

struct BoxPlotSpec {
  std::string title;
  std::string y_label;  ///< with units
  std::vector<BoxGroup> groups;
  int width = 480, height = 360;
  bool y_from_zero = false;
};

/// Box-and-strip plot of groups side by side: per group a box from the first to the third
/// quartile (R type 7) with the median as a line, whiskers to the most extreme values within
/// 1.5 box heights of the box (Tukey), and every value as a dot (spread sideways by a fixed
/// pattern, so the same data give the same picture), each with its value as a tooltip.
/// Throws std::invalid_argument when no group has a finite value.
std::string svg_box_plot(const BoxPlotSpec& spec);

}  // namespace valvesim::postprocess
