#include "tools/render/map_renderer.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include <fmt/format.h>

#include "core/io/atomic_file.h"
#include "core/visibility/visibility_metric.h"
#include "tools/render/picture.h"

namespace fleetmap::render {
namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

Status WritePicture(const std::filesystem::path& path, int width_px, int height_px,
                    const std::function<void(cairo_t*)>& draw) {
  const bool svg = path.extension() == ".svg";
  std::string bytes;
  Surface surface(
      svg ? cairo_svg_surface_create_for_stream(AppendToString, &bytes, width_px, height_px)
          : cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    return Error(path.string() + ": cannot create the picture: " +
                 cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  {
    Context cr(cairo_create(surface.get()));
    draw(cr.get());
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) {
      return Error(path.string() +
                   ": drawing failed: " + cairo_status_to_string(cairo_status(cr.get())));
    }
  }
  if (!svg && cairo_surface_write_to_png_stream(surface.get(), AppendToString, &bytes) !=
                  CAIRO_STATUS_SUCCESS) {
    return Error(path.string() + ": PNG encoding failed");
  }
  cairo_surface_finish(surface.get());  // flushes the SVG stream
  return WriteFileAtomically(path, bytes);
}

namespace {

struct Rgb {
  double r, g, b;
};

// Distinct colours for transmitter clouds.
Rgb Palette(std::size_t i) {
  static constexpr std::array<Rgb, 8> kColors{{{0.12, 0.47, 0.71},
                                               {1.00, 0.50, 0.05},
                                               {0.17, 0.63, 0.17},
                                               {0.84, 0.15, 0.16},
                                               {0.58, 0.40, 0.74},
                                               {0.55, 0.34, 0.29},
                                               {0.89, 0.47, 0.76},
                                               {0.09, 0.75, 0.81}}};
  return kColors[i % kColors.size()];
}

// World box of everything a panel draws.
struct Box {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY);
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(-INFINITY);
  void Add(const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool empty() const { return !(lo.x() <= hi.x()); }
};

Box BoundsOf(const Panel& panel) {
  Box box;
  if (panel.scenario != nullptr) {
    for (const auto& s : panel.scenario->scenario().segments) {
      box.Add(s.a);
      box.Add(s.b);
    }
    for (const auto& p : panel.scenario->scenario().walkable_area) box.Add(p);
    for (const auto& t : panel.scenario->transmitters()) box.Add(t.position);
  }
  if (panel.map != nullptr) {
    const HexGrid& grid = panel.map->visibility.grid();
    for (const auto& cell : panel.map->visibility.cells()) {
      for (const auto& v : grid.CellPolygon(cell.cell)) box.Add(v);
    }
    for (const Transmitter& t : panel.map->transmitters) box.Add(t.position);
  }
  if (box.empty()) {
    box.Add({-1, -1});
    box.Add({1, 1});
  }
  return box;
}

class PanelPainter {
 public:
  PanelPainter(cairo_t* cr, const Panel& panel, double x0, double size)
      : cr_(cr), panel_(panel), x0_(x0), size_(size) {
    const Box box = BoundsOf(panel);
    const double margin = 40.0;
    const Eigen::Vector2d extent = (box.hi - box.lo).cwiseMax(1e-6);
    scale_ = (size - 2 * margin) / std::max(extent.x(), extent.y());
    center_ = 0.5 * (box.lo + box.hi);
  }

  void Paint() {
    cairo_save(cr_);
    cairo_rectangle(cr_, x0_, 0, size_, size_);
    cairo_clip(cr_);
    cairo_set_source_rgb(cr_, 1, 1, 1);
    cairo_paint(cr_);
    if (panel_.map != nullptr) Hexagons();
    if (panel_.scenario != nullptr) Scene();
    if (panel_.map != nullptr) MapTransmitters();
    Title();
    cairo_restore(cr_);
  }

 private:
  void MoveTo(const Eigen::Vector2d& p) {
    const auto s = Screen(p);
    cairo_move_to(cr_, s.x(), s.y());
  }
  void LineTo(const Eigen::Vector2d& p) {
    const auto s = Screen(p);
    cairo_line_to(cr_, s.x(), s.y());
  }
  Eigen::Vector2d Screen(const Eigen::Vector2d& p) const {
    return {x0_ + size_ / 2 + (p.x() - center_.x()) * scale_,
            size_ / 2 - (p.y() - center_.y()) * scale_};
  }
  void Label(const Eigen::Vector2d& p, const std::string& text, double dx, double dy) {
    const auto s = Screen(p);
    cairo_move_to(cr_, s.x() + dx, s.y() + dy);
    cairo_show_text(cr_, text.c_str());
  }

  void Hexagons() {
    const VisibilityMap& vis = panel_.map->visibility;
    for (const auto& cell : vis.cells()) {
      const auto polygon = vis.grid().CellPolygon(cell.cell);
      MoveTo(polygon[0]);
      for (int i = 1; i < 6; ++i) LineTo(polygon[i]);
      cairo_close_path(cr_);
      if (panel_.visibility_of) {
        const auto c = vis.Counter(cell.cell, *panel_.visibility_of);
        if (c && c->seen + c->not_seen > 0.0) {
          const double h = HexRatio(c->seen, c->not_seen);  // 1 visible .. 0 not
          cairo_set_source_rgb(cr_, 0.85 * (1.0 - h) + 0.1, 0.75 * h + 0.1, 0.15);
        } else {
          cairo_set_source_rgb(cr_, 0.85, 0.85, 0.85);
        }
        cairo_fill_preserve(cr_);
      }
      cairo_set_source_rgba(cr_, 0.4, 0.4, 0.4, 0.6);
      cairo_set_line_width(cr_, 0.5);
      cairo_stroke(cr_);
    }
  }

  void Scene() {
    const Scenario& s = panel_.scenario->scenario();
    for (const auto& obstacle : s.obstacles) {
      MoveTo(obstacle[0]);
      for (std::size_t i = 1; i < obstacle.size(); ++i) LineTo(obstacle[i]);
      cairo_close_path(cr_);
      cairo_set_source_rgb(cr_, 0.45, 0.45, 0.45);
      cairo_fill(cr_);
    }
    cairo_set_line_width(cr_, 3.0);
    cairo_set_source_rgb(cr_, 0, 0, 0);
    for (const auto& seg : s.segments) {
      MoveTo(seg.a);
      LineTo(seg.b);
      cairo_stroke(cr_);
    }
    if (panel_.draw_tracks) {
      cairo_set_line_width(cr_, 1.5);
      for (const auto& track : s.tracks) {
        cairo_set_source_rgba(cr_, 0.1, 0.2, 0.9, 0.7);
        MoveTo(track.waypoints[0]);
        for (std::size_t i = 1; i < track.waypoints.size(); ++i) LineTo(track.waypoints[i]);
        cairo_stroke(cr_);
      }
    }
    cairo_set_font_size(cr_, 12);
    for (const SceneTransmitter& t : panel_.scenario->transmitters()) {
      const auto c = Screen(t.position);
      cairo_move_to(cr_, c.x(), c.y() - 8);
      cairo_line_to(cr_, c.x() - 7, c.y() + 5);
      cairo_line_to(cr_, c.x() + 7, c.y() + 5);
      cairo_close_path(cr_);
      if (t.is_virtual) {
        cairo_set_source_rgb(cr_, 0.95, 0.45, 0.75);
      } else {
        cairo_set_source_rgb(cr_, 0.85, 0.1, 0.1);
      }
      cairo_fill(cr_);
      cairo_set_source_rgb(cr_, 0, 0, 0);
      Label(t.position, t.name, 9, 4);
    }
  }

  void MapTransmitters() {
    cairo_set_font_size(cr_, 12);
    for (std::size_t k = 0; k < panel_.map->transmitters.size(); ++k) {
      const Transmitter& t = panel_.map->transmitters[k];
      const Rgb color = Palette(k);
      cairo_set_source_rgba(cr_, color.r, color.g, color.b, 0.5);
      for (const Particle& p : t.particles) {
        const auto s = Screen(p.position);
        cairo_arc(cr_, s.x(), s.y(), 1.5, 0, 2 * std::numbers::pi);
        cairo_fill(cr_);
      }
      const auto c = Screen(t.position);
      cairo_set_source_rgb(cr_, 0, 0, 0);
      cairo_set_line_width(cr_, 2.0);
      cairo_move_to(cr_, c.x() - 6, c.y() - 6);
      cairo_line_to(cr_, c.x() + 6, c.y() + 6);
      cairo_move_to(cr_, c.x() - 6, c.y() + 6);
      cairo_line_to(cr_, c.x() + 6, c.y() - 6);
      cairo_stroke(cr_);
      cairo_set_source_rgb(cr_, color.r * 0.6, color.g * 0.6, color.b * 0.6);
      Label(t.position, std::to_string(t.id), 8, -8);
    }
  }

  void Title() {
    cairo_set_source_rgb(cr_, 0, 0, 0);
    cairo_set_font_size(cr_, 16);
    cairo_move_to(cr_, x0_ + 12, 24);
    cairo_show_text(cr_, panel_.title.c_str());
    // Scale bar.
    // The largest 1, 2 or 5 x 10^k metres not above a fifth of the panel.
    const double fifth = size_ / scale_ / 5;
    const double decade = std::pow(10.0, std::floor(std::log10(fifth)));
    const double metres = fifth >= 5 * decade   ? 5 * decade
                          : fifth >= 2 * decade ? 2 * decade
                                                : decade;
    cairo_set_line_width(cr_, 2.0);
    cairo_move_to(cr_, x0_ + 12, size_ - 14);
    cairo_line_to(cr_, x0_ + 12 + metres * scale_, size_ - 14);
    cairo_stroke(cr_);
    cairo_set_font_size(cr_, 11);
    cairo_move_to(cr_, x0_ + 16 + metres * scale_, size_ - 10);
    cairo_show_text(cr_, fmt::format("{} m", metres).c_str());
  }

  cairo_t* cr_;
  const Panel& panel_;
  double x0_;
  double size_;
  double scale_ = 1.0;
  Eigen::Vector2d center_ = Eigen::Vector2d::Zero();
};

}  // namespace

Status RenderPanels(std::span<const Panel> panels, const std::filesystem::path& path,
                    int panel_px) {
  return WritePicture(path, panel_px * static_cast<int>(panels.size()), panel_px, [&](cairo_t* cr) {
    for (std::size_t i = 0; i < panels.size(); ++i) {
      PanelPainter(cr, panels[i], static_cast<double>(i) * panel_px, panel_px).Paint();
    }
  });
}

}  // namespace fleetmap::render
