#ifndef FLEETMAP_TOOLS_RENDER_MAP_RENDERER_H_
#define FLEETMAP_TOOLS_RENDER_MAP_RENDERER_H_

#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "core/scenario/scenario_geometry.h"

namespace fleetmap::render {

// One panel of a figure, in its own world frame (like thesis Figs. 4.2,
// 4.4-4.6): an optional scenario (walls, obstacles, tracks, true
// transmitters) and an optional hybrid map (hexagons, transmitter clouds and
// means). With visibility_of set, hexagons are filled by the H ratio
// (eq. 3.12) of that transmitter from green (visible) to red (not visible),
// grey where the map holds nothing for it; otherwise only outlined.
struct Panel {
  std::string title;
  const ScenarioGeometry* scenario = nullptr;
  const HybridMap* map = nullptr;
  std::optional<TransmitterId> visibility_of;
  bool draw_tracks = true;
};

// Draws the panels side by side, each panel_px square, and writes the picture
// atomically: SVG when path ends in .svg, else PNG.
Status RenderPanels(std::span<const Panel> panels, const std::filesystem::path& path,
                    int panel_px = 640);

}  // namespace fleetmap::render

#endif  // FLEETMAP_TOOLS_RENDER_MAP_RENDERER_H_
