// Offscreen rendering of scenes to RGBA images: OpenGL ES 3 through EGL, no window system
// (pipeline/render_context.h picks the EGL display). Thumbnails for other commands come from
// render_thumbnail(); contact sheets from pipeline/contact_sheet.h; docs/rendering.md.
//
// Frames: the scene frame of io::Scene (file units, Scene::up_axis up). Images: rows top to
// bottom, sRGB, straight alpha (io/image.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/image.h"
#include "io/scene.h"
#include "pipeline/render_context.h"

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
    part,        ///< palette_color(part index)
    class_id,    ///< palette_color(equivalence class id): RenderOptions::class_ids
    material,    ///< the file's materials: base colour times base-colour texture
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

/// A fitted camera: right-handed view space (camera looks along -Z, +Y up in the image), GL
/// clip space. Matrices are 4x4, column vectors: clip = projection * view * world.
struct Camera {
    Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        ///< scene frame -> view space
    Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  ///< view space -> clip space
    Eigen::Vector3d eye = Eigen::Vector3d::Zero();             ///< scene frame
    double near_plane = 0.1;  ///< view-space distances, file units
    double far_plane = 100.0;
};

/// The camera `render` uses: looking at `bounds` from `options.view`, fitted so that the 8
/// corners of the box project inside the image with `options.margin` free on each side
/// (orthographic: the box's projection is centred and touches the margin on its limiting
/// axis). Degenerate bounds (a point) get a unit-size box around them.
Camera fit_camera(const io::Bounds& bounds, io::UpAxis up, const RenderOptions& options);

/// Pixel coordinates (x right, y down from the top-left corner, pixel centres at +0.5) of a
/// scene-frame point seen by `camera` in a width x height image.
Eigen::Vector2d project_to_pixel(const Camera& camera, const Eigen::Vector3d& point, int width,
                                 int height);

/// The stable part palette: colour i (sRGB bytes). The first 20 are hand-picked to be
/// distinct; beyond that hues follow the golden angle. Negative i gives grey.
std::array<std::uint8_t, 3> palette_color(int index);

/// The colour (sRGB bytes) each part is drawn with in ColorMode::part / class_id before
/// lighting, in Scene::parts order. Throws Error(usage) when class_ids has the wrong length.
std::vector<std::array<std::uint8_t, 3>> part_colors(const io::Scene& scene,
                                                     const RenderOptions& options);

/// Renders scenes with one EGL context, reused across calls (creating one costs tens of
/// milliseconds on llvmpipe). Not thread-safe: use one Renderer per thread.
class Renderer {
public:
    /// Opens the EGL display and context (see GlContext for the errors it throws).
    explicit Renderer(const EglOptions& egl = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// One image of the scene.
    ///
    /// Same scene + options on the same machine and driver -> the same pixels. Throws
    /// Error(geometry) for a scene without triangles or a GL failure, Error(usage) for a size
    /// the GL implementation cannot render or bad options.
    io::Image render(const io::Scene& scene, const RenderOptions& options);

    /// One image per view (options.view is ignored); the meshes are uploaded once.
    std::vector<io::Image> render_views(const io::Scene& scene, const std::vector<View>& views,
                                        const RenderOptions& options);

    /// Which EGL display and GL implementation renders ("EGL surfaceless: OpenGL ES 3.2 Mesa
    /// 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)").
    const std::string& description() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// A thumbnail: one image of the scene with its own short-lived Renderer, for other commands'
/// `--thumbnail`. Loops over many scenes should hold a Renderer instead.
io::Image render_thumbnail(const io::Scene& scene, const RenderOptions& options = {},
                           const EglOptions& egl = {});

}  // namespace partasm::pipeline
