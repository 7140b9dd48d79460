// The part palette and the colour of each part under a colour mode.
#include "pipeline/render/palette.h"

#include <cmath>
#include <map>
#include <string>

#include "io/error.h"

namespace partasm::pipeline {

std::array<std::uint8_t, 3> palette_color(int index) {
    static constexpr std::array<std::array<std::uint8_t, 3>, 20> kPalette{{
        {66, 133, 244}, {234, 67, 53},  {251, 188, 5},  {52, 168, 83},   {171, 71, 188},
        {255, 112, 67}, {0, 172, 193},  {236, 64, 122}, {124, 179, 66},  {92, 107, 192},
        {255, 167, 38}, {38, 166, 154}, {141, 110, 99}, {120, 144, 156}, {212, 225, 87},
        {126, 87, 194}, {41, 182, 246}, {239, 83, 80},  {102, 187, 106}, {255, 202, 40},
    }};
    if (index < 0) return {160, 160, 160};
    if (index < static_cast<int>(kPalette.size())) return kPalette[index];
    // Golden-angle hues, fixed saturation and value (HSV -> RGB).
    const double h = std::fmod(index * 0.6180339887498949, 1.0) * 6.0, s = 0.55, v = 0.85;
    const int sector = static_cast<int>(h) % 6;
    const double f = h - std::floor(h);
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r = v, g = t, bl = p;
    switch (sector) {
        case 0:
            r = v;
            g = t;
            bl = p;
            break;
        case 1:
            r = q;
            g = v;
            bl = p;
            break;
        case 2:
            r = p;
            g = v;
            bl = t;
            break;
        case 3:
            r = p;
            g = q;
            bl = v;
            break;
        case 4:
            r = t;
            g = p;
            bl = v;
            break;
        default:
            r = v;
            g = p;
            bl = q;
            break;
    }
    const auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(x * 255.0)); };
    return {byte(r), byte(g), byte(bl)};
}

std::vector<std::array<std::uint8_t, 3>> part_colors(const io::Scene& scene,
                                                     const RenderOptions& options) {
    std::vector<std::array<std::uint8_t, 3>> colors;
    colors.reserve(scene.parts.size());
    if (options.color == ColorMode::class_id) {
        if (!options.class_ids.empty()) {
            if (options.class_ids.size() != scene.parts.size())
                throw Error(ErrorKind::usage,
                            "class ids: " + std::to_string(options.class_ids.size()) +
                                " given for " + std::to_string(scene.parts.size()) + " parts");
            for (int id : options.class_ids) colors.push_back(palette_color(id));
            return colors;
        }
        // Classes by label, numbered in order of first appearance.
        std::map<std::string, int> by_label;
        int next = 0;
        for (const io::Part& part : scene.parts) {
            int id = 0;
            if (part.label.empty()) {
                id = next++;
            } else {
                auto [it, inserted] = by_label.emplace(part.label, next);
                if (inserted) ++next;
                id = it->second;
            }
            colors.push_back(palette_color(id));
        }
        return colors;
    }
    for (std::size_t i = 0; i < scene.parts.size(); ++i)
        colors.push_back(palette_color(static_cast<int>(i)));
    return colors;
}

}  // namespace partasm::pipeline
