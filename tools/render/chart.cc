#include "tools/render/chart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "tools/render/picture.h"

namespace fleetmap::render {
namespace {

// One axis: the data range mapped to [0, 1], and its ticks.
struct Axis {
  bool log = false;
  double lo = 0.0, hi = 1.0;  // in axis units (log10 of the value on a log axis)

  double Unit(double value) const {
    const double a = log ? std::log10(value) : value;
    return (a - lo) / (hi - lo);
  }
};

Axis MakeAxis(bool log, double lo, double hi) {
  Axis axis{log, log ? std::log10(lo) : lo, log ? std::log10(hi) : hi};
  if (axis.hi - axis.lo < 1e-12) {  // one value: a unit range around it
    axis.lo -= 0.5;
    axis.hi += 0.5;
  }
  if (log) {  // whole decades
    axis.lo = std::floor(axis.lo);
    axis.hi = std::max(std::ceil(axis.hi), axis.lo + 1.0);
  } else {  // 5 % margins, from 0 where the data starts near it
    const double pad = 0.05 * (axis.hi - axis.lo);
    axis.lo = axis.lo >= 0.0 && axis.lo < 0.25 * (axis.hi - axis.lo) ? 0.0 : axis.lo - pad;
    axis.hi += pad;
  }
  return axis;
}

// Tick values: decades (with 2 and 5 where the axis spans at most two), or
// 1-2-5 steps for about six ticks.
std::vector<double> Ticks(const Axis& axis) {
  std::vector<double> ticks;
  if (axis.log) {
    const bool fine = axis.hi - axis.lo <= 2.0;
    for (double d = axis.lo; d <= axis.hi + 1e-9; d += 1.0) {
      for (const double m : {1.0, 2.0, 5.0}) {
        if (m != 1.0 && !fine) continue;
        const double v = m * std::pow(10.0, d);
        if (std::log10(v) <= axis.hi + 1e-9) ticks.push_back(v);
      }
    }
    return ticks;
  }
  const double raw = (axis.hi - axis.lo) / 6.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  for (double v = std::ceil(axis.lo / step) * step; v <= axis.hi + 1e-9 * step; v += step) {
    ticks.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
  }
  return ticks;
}

std::string TickLabel(double v) { return fmt::format("{:g}", v); }

constexpr double kColours[][3] = {{0.12, 0.39, 0.71}, {0.85, 0.33, 0.10}, {0.17, 0.60, 0.20},
                                  {0.58, 0.30, 0.68}, {0.55, 0.55, 0.10}, {0.10, 0.60, 0.65}};

}  // namespace

Status WriteLineChart(const std::filesystem::path& path, const LineChart& chart, int width_px,
                      int height_px) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (const ChartSeries& s : chart.series) {
    if (s.x.size() != s.y.size()) {
      return Error(fmt::format("{}: series '{}' has {} x and {} y values", path.string(), s.name,
                               s.x.size(), s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      for (const auto& [value, log, axis] :
           {std::tuple{s.x[i], chart.log_x, "x"}, std::tuple{s.y[i], chart.log_y, "y"}}) {
        if (!std::isfinite(value) || (log && value <= 0.0)) {
          return Error(fmt::format("{}: series '{}' point {}: {} = {} is not {}", path.string(),
                                   s.name, i, axis, value,
                                   log ? "positive (logarithmic axis)" : "finite"));
        }
      }
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  }
  if (!std::isfinite(x_lo)) return Error(path.string() + ": the chart has no point");
  const Axis ax = MakeAxis(chart.log_x, x_lo, x_hi);
  const Axis ay = MakeAxis(chart.log_y, y_lo, y_hi);
  constexpr double kLeft = 72, kRight = 20, kTop = 34, kBottom = 52;
  const double plot_w = width_px - kLeft - kRight, plot_h = height_px - kTop - kBottom;
  const auto px = [&](double x) { return kLeft + ax.Unit(x) * plot_w; };
  const auto py = [&](double y) { return kTop + (1.0 - ay.Unit(y)) * plot_h; };

  return WritePicture(path, width_px, height_px, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    const auto text = [&](const std::string& s, double x, double y, double align_x,
                          double align_y) {
      cairo_text_extents_t e;
      cairo_text_extents(cr, s.c_str(), &e);
      cairo_move_to(cr, x - align_x * e.width - e.x_bearing, y - align_y * e.height - e.y_bearing);
      cairo_show_text(cr, s.c_str());
    };
    // Grid lines and tick labels.
    cairo_set_font_size(cr, 11);
    cairo_set_line_width(cr, 1.0);
    for (const double t : Ticks(ax)) {
      cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
      cairo_move_to(cr, std::round(px(t)) + 0.5, kTop);
      cairo_line_to(cr, std::round(px(t)) + 0.5, kTop + plot_h);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      text(TickLabel(t), px(t), kTop + plot_h + 6, 0.5, 0.0);
    }
    for (const double t : Ticks(ay)) {
      cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
      cairo_move_to(cr, kLeft, std::round(py(t)) + 0.5);
      cairo_line_to(cr, kLeft + plot_w, std::round(py(t)) + 0.5);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      text(TickLabel(t), kLeft - 6, py(t), 1.0, 0.5);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_rectangle(cr, kLeft + 0.5, kTop + 0.5, plot_w, plot_h);
    cairo_stroke(cr);
    // Title and axis labels.
    cairo_set_font_size(cr, 13);
    text(chart.title, width_px / 2.0, 10, 0.5, 0.0);
    cairo_set_font_size(cr, 12);
    text(chart.x_label, kLeft + plot_w / 2.0, height_px - 8, 0.5, 1.0);
    cairo_save(cr);
    cairo_translate(cr, 14, kTop + plot_h / 2.0);
    cairo_rotate(cr, -M_PI / 2.0);
    text(chart.y_label, 0, 0, 0.5, 0.5);
    cairo_restore(cr);
    // Series, clipped to the plot, then the legend (top left).
    cairo_save(cr);
    cairo_rectangle(cr, kLeft, kTop, plot_w, plot_h);
    cairo_clip(cr);
    for (std::size_t s = 0; s < chart.series.size(); ++s) {
      const ChartSeries& series = chart.series[s];
      const double* c = kColours[s % std::size(kColours)];
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      cairo_set_line_width(cr, 2.0);
      if (series.lines) {
        for (std::size_t i = 0; i < series.x.size(); ++i) {
          (i == 0 ? cairo_move_to : cairo_line_to)(cr, px(series.x[i]), py(series.y[i]));
        }
        cairo_stroke(cr);
      }
      for (std::size_t i = 0; i < series.x.size(); ++i) {
        cairo_arc(cr, px(series.x[i]), py(series.y[i]), series.lines ? 2.5 : 3.0, 0, 2 * M_PI);
        cairo_fill(cr);
      }
    }
    cairo_restore(cr);
    cairo_set_font_size(cr, 11);
    double legend_x = kLeft + 10, legend_y = kTop + 14;
    if (chart.legend_bottom_right) {
      double widest = 0.0;
      for (const ChartSeries& series : chart.series) {
        cairo_text_extents_t e;
        cairo_text_extents(cr, series.name.c_str(), &e);
        widest = std::max(widest, e.width);
      }
      legend_x = kLeft + plot_w - 44 - widest;
      legend_y = kTop + plot_h - 8 - 16.0 * static_cast<double>(chart.series.size() - 1);
    }
    for (std::size_t s = 0; s < chart.series.size(); ++s) {
      const double* c = kColours[s % std::size(kColours)];
      const double y = legend_y + 16.0 * static_cast<double>(s);
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      cairo_rectangle(cr, legend_x, y - 4, 18, 4);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(chart.series[s].name, legend_x + 24, y - 2, 0.0, 0.5);
    }
  });
}

}  // namespace fleetmap::render
