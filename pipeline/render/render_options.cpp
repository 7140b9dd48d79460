// Parsing the names of views, colour modes, projections and backgrounds.
#include "pipeline/render/render_options.h"

#include <algorithm>

#include "io/error.h"

namespace partasm::pipeline {

View parse_view(const std::string& text) {
    if (text == "iso") return View::iso;
    if (text == "front") return View::front;
    if (text == "side") return View::side;
    if (text == "top") return View::top;
    throw Error(ErrorKind::usage, "unknown view '" + text + "' (iso, front, side, top)");
}

std::vector<View> parse_views(const std::string& text) {
    std::vector<View> views;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string name = text.substr(start, comma - start);
        if (!name.empty()) views.push_back(parse_view(name));
        start = comma + 1;
    }
    if (views.empty()) throw Error(ErrorKind::usage, "no view given (iso, front, side, top)");
    return views;
}

const char* to_string(View view) {
    switch (view) {
        case View::iso: return "iso";
        case View::front: return "front";
        case View::side: return "side";
        case View::top: return "top";
    }
    return "iso";
}

ColorMode parse_color_mode(const std::string& text) {
    if (text == "part") return ColorMode::part;
    if (text == "class") return ColorMode::class_id;
    if (text == "material") return ColorMode::material;
    throw Error(ErrorKind::usage, "unknown colour mode '" + text + "' (part, class, material)");
}

const char* to_string(ColorMode mode) {
    switch (mode) {
        case ColorMode::part: return "part";
        case ColorMode::class_id: return "class";
        case ColorMode::material: return "material";
    }
    return "part";
}

Projection parse_projection(const std::string& text) {
    if (text == "perspective") return Projection::perspective;
    if (text == "orthographic" || text == "ortho") return Projection::orthographic;
    throw Error(ErrorKind::usage, "unknown projection '" + text + "' (perspective, orthographic)");
}

Background parse_background(const std::string& text) {
    if (text == "white") return Background::white;
    if (text == "transparent") return Background::transparent;
    throw Error(ErrorKind::usage, "unknown background '" + text + "' (white, transparent)");
}

}  // namespace partasm::pipeline
