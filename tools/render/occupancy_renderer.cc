#include "tools/render/occupancy_renderer.h"

#include <algorithm>
#include <string>

#include <fmt/format.h>

#include "core/common/result.h"
#include "tools/render/picture.h"

namespace fleetmap::render {

Status RenderOccupancySlices(const occupancy::VoxelGrid& grid, std::span<const std::int64_t> cells,
                             std::span<const double> p_occupied,
                             std::span<const Eigen::Vector3d> track,
                             const std::filesystem::path& path, int max_panel_px) {
  FLEETMAP_CHECK(cells.size() == p_occupied.size(), "one probability per cell");
  // Pixels per cell: the larger side of a layer fits max_panel_px.
  const double px =
      std::max(1.0, std::floor(static_cast<double>(max_panel_px) / std::max(grid.nx(), grid.ny())));
  const int panel_w = static_cast<int>(px * grid.nx());
  const int panel_h = static_cast<int>(px * grid.ny());
  constexpr int kGap = 8, kTitle = 18, kColumns = 3;
  const int columns = std::min(grid.nz(), kColumns);
  const int rows = (grid.nz() + columns - 1) / columns;
  const int width = columns * (panel_w + kGap) + kGap;
  const int height = rows * (panel_h + kTitle + kGap) + kGap;
  // Top-left corner of layer z's panel (below its title).
  const auto panel_x = [&](int z) { return double(kGap + (z % columns) * (panel_w + kGap)); };
  const auto panel_y = [&](int z) {
    return double(kGap + (z / columns) * (panel_h + kTitle + kGap) + kTitle);
  };
  return WritePicture(path, width, height, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    for (int z = 0; z < grid.nz(); ++z) {
      const double x0 = panel_x(z);
      const double y0 = panel_y(z);
      cairo_set_source_rgb(cr, 0.85, 0.9, 1.0);  // not observed
      cairo_rectangle(cr, x0, y0, panel_w, panel_h);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
      cairo_set_font_size(cr, 12);
      const std::string title =
          fmt::format("{:g}-{:g} m", z * grid.cell_m(), (z + 1) * grid.cell_m());
      cairo_move_to(cr, x0, y0 - kTitle + 12);
      cairo_show_text(cr, title.c_str());
    }
    // Cells, north up: row iy is drawn from the bottom.
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Eigen::Vector3i c = grid.Coordinates(cells[i]);
      const double x0 = panel_x(c.z()) + c.x() * px;
      const double y0 = panel_y(c.z()) + (grid.ny() - 1 - c.y()) * px;
      const double shade = 1.0 - std::clamp(p_occupied[i], 0.0, 1.0);
      cairo_set_source_rgb(cr, shade, shade, shade);
      cairo_rectangle(cr, x0, y0, px, px);
      cairo_fill(cr);
    }
    if (track.empty()) return;
    cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
    for (int z = 0; z < grid.nz(); ++z) {
      const double x0 = panel_x(z);
      const double y0 = panel_y(z);
      for (const Eigen::Vector3d& p : track) {
        const double u = (p.x() - grid.origin().x()) / grid.cell_m() * px;
        const double v = (p.y() - grid.origin().y()) / grid.cell_m() * px;
        if (u < 0 || v < 0 || u > panel_w || v > panel_h) continue;
        cairo_rectangle(cr, x0 + u - 0.75, y0 + panel_h - v - 0.75, 1.5, 1.5);
      }
      cairo_fill(cr);
    }
  });
}

}  // namespace fleetmap::render
