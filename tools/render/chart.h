#ifndef FLEETMAP_TOOLS_RENDER_CHART_H_
#define FLEETMAP_TOOLS_RENDER_CHART_H_

// Line charts of measured results (fleetmap eval's Figs. 4.7 and 4.8) with
// cairo: axes with ticks (linear or decades), one colour per series, a
// legend. PNG, or SVG when the path ends in .svg; written atomically.

#include <filesystem>
#include <string>
#include <vector>

#include "core/common/result.h"

namespace fleetmap::render {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  bool lines = true;  // false: markers only
};

struct LineChart {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<ChartSeries> series;
  bool legend_bottom_right = false;  // else top left
};

// Errors (nothing written): no point at all, x and y of different lengths,
// a value that is not finite, or not positive on a logarithmic axis; the
// message names the series and the value.
Status WriteLineChart(const std::filesystem::path& path, const LineChart& chart, int width_px = 720,
                      int height_px = 440);

}  // namespace fleetmap::render

#endif  // FLEETMAP_TOOLS_RENDER_CHART_H_
