// The colours parts are drawn with: a stable palette, and each part's colour under a colour mode.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "io/scene.h"
#include "pipeline/render/render_options.h"

namespace partasm::pipeline {

/// The stable part palette: colour i (sRGB bytes). The first 20 are hand-picked to be
/// distinct; beyond that hues follow the golden angle. Negative i gives grey.
std::array<std::uint8_t, 3> palette_color(int index);

/// The colour (sRGB bytes) each part is drawn with in ColorMode::part / class_id before
/// lighting, in Scene::parts order. Throws Error(usage) when class_ids has the wrong length.
std::vector<std::array<std::uint8_t, 3>> part_colors(const io::Scene& scene,
                                                     const RenderOptions& options);

}  // namespace partasm::pipeline
