// What a render looks like: view, projection, colours, size, background (pipeline/render/renderer.h
// draws it; docs/rendering.md). No GL types.
#pragma once

#include <string>
#include <vector>

namespace partasm::pipeline {

/// Where the camera looks from, relative to the scene's up axis U, its right R and its front F
/// (the side facing the viewer; for +Y up: R = +X, F = +Z; +Z up: R = +X, F = -Y; +X up:
/// R = +Y, F = -Z).
enum class View {
    iso,    ///< 3/4 view from front-right-above: 45 degrees azimuth from F toward R, 30 up
    front,  ///< from F, U up in the image
    side,   ///< from R (the right side), U up in the image
    top,    ///< from U, looking down, F at the bottom of the image
};

/// "iso" / "front" / "side" / "top"; throws Error(usage) otherwise.
View parse_view(const std::string& text);
/// A comma-separated list of views ("iso,front"); throws Error(usage) on an unknown name or
/// an empty list.
std::vector<View> parse_views(const std::string& text);
const char* to_string(View view);

/// How parts get their colour.
enum class ColorMode {
    part,      ///< palette_color(part index)
    class_id,  ///< palette_color(equivalence class id): RenderOptions::class_ids
    material,  ///< the file's materials: base colour times base-colour texture
};

/// "part" / "class" / "material"; throws Error(usage) otherwise.
ColorMode parse_color_mode(const std::string& text);
const char* to_string(ColorMode mode);

enum class Projection { perspective, orthographic };
/// "perspective" / "orthographic" (or "ortho"); throws Error(usage) otherwise.
Projection parse_projection(const std::string& text);

enum class Background { white, transparent };
/// "white" / "transparent"; throws Error(usage) otherwise.
Background parse_background(const std::string& text);

struct RenderOptions {
    int width = 512;   ///< image width in pixels, 1..GL_MAX_RENDERBUFFER_SIZE
    int height = 512;  ///< image height in pixels
    View view = View::iso;
    Projection projection = Projection::perspective;
    /// Vertical field of view of the perspective camera, degrees.
    double fov_y_degrees = 30.0;
    /// Fraction of the image width and height left free on each side of the model's
    /// projected bounding box (0 <= margin < 0.5).
    double margin = 0.05;
    ColorMode color = ColorMode::part;
    /// ColorMode::class_id: one class id per part (in Scene::parts order); parts with equal ids
    /// share a colour, a negative id is drawn grey. Empty: parts with equal non-empty
    /// Part::label share a class, every unlabelled part is its own class.
    std::vector<int> class_ids;
    Background background = Background::white;
    /// Dark outlines along silhouettes, part boundaries and depth jumps within a part.
    bool outline = false;
    /// MSAA samples (default 4); clamped to what the GL implementation offers; 1 = no MSAA.
    int samples = 4;
};

}  // namespace partasm::pipeline
