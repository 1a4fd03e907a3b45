#include "postprocess/report/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/io/xml_escape.hpp"
#include "postprocess/cohort/statistics.hpp"

namespace valvesim::postprocess {

using io::xml_escape;

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(std::isfinite(lo) && std::isfinite(hi))) {
    throw std::invalid_argument("nice_ticks: the range must be finite");
  }
  if (hi < lo) std::swap(lo, hi);
  if (hi == lo) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  const double first = std::floor(lo / step) * step, last = std::ceil(hi / step) * step;
  std::vector<double> ticks;
  const int n = static_cast<int>(std::lround((last - first) / step));
  for (int i = 0; i <= n; ++i) {
    const double t = first + i * step;
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

namespace {

std::string tick_label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

// The parts both plots share: the <svg> element, the title, the plotting frame, the y
// grid with its tick labels and the y label. Returns the open document.
struct PlotArea {
  double left, right, top, bottom;  ///< the plotting frame [px]
  double ya, yb;                    ///< y range of the frame
  double py(double y) const { return bottom - (y - ya) / (yb - ya) * (bottom - top); }
};

PlotArea plot_area(int width, int height, const std::vector<double>& yt) {
  return {64, width - 16.0, 32, height - 48.0, yt.front(), yt.back()};
}

std::string open_plot(int width, int height, const std::string& title, const std::string& y_label,
                      const std::vector<double>& yt, const PlotArea& a) {
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} "
      "{}\" font-family=\"sans-serif\" font-size=\"12\">\n",
      width, height, width, height);
  svg +=
      fmt::format("<text x=\"{:.1f}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
                  0.5 * (a.left + a.right), xml_escape(title));
  svg += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"#444\"/>\n",
      a.left, a.top, a.right - a.left, a.bottom - a.top);
  const double ys = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double t : yt) {
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
        a.left, a.py(t), a.right, a.left - 6, a.py(t) + 4, tick_label(t, ys));
  }
  svg += fmt::format(
      "<text x=\"16\" y=\"{0:.1f}\" text-anchor=\"middle\" transform=\"rotate(-90 16 "
      "{0:.1f})\">{1}</text>\n",
      0.5 * (a.top + a.bottom), xml_escape(y_label));
  return svg;
}

}  // namespace

std::string svg_line_plot(const PlotSpec& spec) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : spec.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("svg_line_plot: series '" + s.label +
                                  "' has x and y of different lengths");
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!std::isfinite(x0)) throw std::invalid_argument("svg_line_plot: no finite point to plot");
  if (spec.y_from_zero) {
    y0 = std::min(y0, 0.0);
    y1 = std::max(y1, 0.0);
  }
  const std::vector<double> xt = nice_ticks(x0, x1), yt = nice_ticks(y0, y1);
  const PlotArea a = plot_area(spec.width, spec.height, yt);
  const double left = a.left, right = a.right, top = a.top, bottom = a.bottom;
  const double xa = xt.front(), xb = xt.back();
  auto px = [&](double x) { return left + (x - xa) / (xb - xa) * (right - left); };
  auto py = [&](double y) { return a.py(y); };

  std::string svg = open_plot(spec.width, spec.height, spec.title, spec.y_label, yt, a);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  for (double t : xt) {
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4}</text>\n",
        px(t), top, bottom, bottom + 16, tick_label(t, xs));
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                     0.5 * (left + right), spec.height - 12.0, xml_escape(spec.x_label));
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const PlotSeries& s = spec.series[k];
    // One path; a NaN starts a new subpath after it (M instead of L).
    std::string d;
    bool pen_down = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen_down = false;
        continue;
      }
      d += fmt::format("{}{:.2f},{:.2f} ", pen_down ? 'L' : 'M', px(s.x[i]), py(s.y[i]));
      pen_down = true;
    }
    svg += fmt::format(
        "<path d=\"{}\" fill=\"none\" stroke=\"{}\" "
        "stroke-width=\"1.5\"><title>{}</title></path>\n",
        d, xml_escape(s.colour), xml_escape(s.label));
    const double ly = top + 14.0 + 16.0 * static_cast<double>(k);
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"{3}\" "
        "stroke-width=\"2\"/><text x=\"{4:.1f}\" y=\"{5:.1f}\">{6}</text>\n",
        right - 150, ly, right - 130, xml_escape(s.colour), right - 124, ly + 4,
        xml_escape(s.label));
  }
  svg += "</svg>\n";
  return svg;
}

std::string svg_box_plot(const BoxPlotSpec& spec) {
  std::vector<std::vector<double>> sorted;
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  for (const BoxGroup& g : spec.groups) {
    std::vector<double> v;
    for (double x : g.values)
      if (std::isfinite(x)) v.push_back(x);
    std::sort(v.begin(), v.end());
    if (!v.empty()) {
      y0 = std::min(y0, v.front());
      y1 = std::max(y1, v.back());
    }
    sorted.push_back(std::move(v));
  }
  if (!std::isfinite(y0)) throw std::invalid_argument("svg_box_plot: no finite value to plot");
  if (spec.y_from_zero) {
    y0 = std::min(y0, 0.0);
    y1 = std::max(y1, 0.0);
  }
  const std::vector<double> yt = nice_ticks(y0, y1);
  const PlotArea a = plot_area(spec.width, spec.height, yt);
  const double left = a.left, right = a.right, bottom = a.bottom;
  auto py = [&](double y) { return a.py(y); };
  const double slot = (right - left) / static_cast<double>(std::max<std::size_t>(1, sorted.size()));
  const double half_box = 0.25 * slot;
  std::string svg = open_plot(spec.width, spec.height, spec.title, spec.y_label, yt, a);
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const BoxGroup& g = spec.groups[k];
    const std::vector<double>& v = sorted[k];
    const double cx = left + (static_cast<double>(k) + 0.5) * slot;
    const std::string colour = xml_escape(g.colour);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", cx,
                       bottom + 16, xml_escape(g.label));
    if (v.empty()) continue;
    const double q1 = quantile_sorted(v, 0.25), q2 = quantile_sorted(v, 0.5),
                 q3 = quantile_sorted(v, 0.75), reach = 1.5 * (q3 - q1);
    double lo = q1, hi = q3;  // whisker ends: the extreme values within reach of the box
    for (double x : v) {
      if (x >= q1 - reach) lo = std::min(lo, x);
      if (x <= q3 + reach) hi = std::max(hi, x);
    }
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\"/>"
        "<line x1=\"{0:.1f}\" y1=\"{4:.1f}\" x2=\"{0:.1f}\" y2=\"{5:.1f}\" stroke=\"{3}\"/>\n",
        cx, py(lo), py(q1), colour, py(q3), py(hi));
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\" "
        "fill-opacity=\"0.25\" stroke=\"{}\"/>\n",
        cx - half_box, py(q3), 2 * half_box, std::max(0.5, py(q1) - py(q3)), colour, colour);
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"2\"><title>median {:.4g}</title></line>\n",
        cx - half_box, py(q2), cx + half_box, py(q2), colour, q2);
    for (std::size_t i = 0; i < v.size(); ++i) {
      // golden-ratio pattern in [-0.6, 0.6] box half-widths
      const double f = std::fmod(0.618033988749895 * static_cast<double>(i + 1), 1.0) - 0.5;
      svg += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" "
          "fill=\"{}\"><title>{:.4g}</title></circle>\n",
          cx + 1.2 * f * half_box, py(v[i]), colour, v[i]);
    }
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace valvesim::postprocess
