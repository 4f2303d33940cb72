#ifndef FLEETMAP_TOOLS_RENDER_PICTURE_H_
#define FLEETMAP_TOOLS_RENDER_PICTURE_H_

// Internal to tools/render: one cairo picture drawn by a callback and
// written atomically, SVG when the path ends in .svg, else PNG.

#include <cairo.h>

#include <filesystem>
#include <functional>

#include "core/common/result.h"

namespace fleetmap::render {

Status WritePicture(const std::filesystem::path& path, int width_px, int height_px,
                    const std::function<void(cairo_t*)>& draw);

}  // namespace fleetmap::render

#endif  // FLEETMAP_TOOLS_RENDER_PICTURE_H_
