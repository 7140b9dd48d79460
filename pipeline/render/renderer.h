// Offscreen rendering of scenes to RGBA images: OpenGL ES 3 through EGL, no window system
// (pipeline/render/context.h picks the EGL display). Thumbnails for other commands come from
// render_thumbnail(); contact sheets from pipeline/render/contact_sheet.h; docs/rendering.md.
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
#include "pipeline/render/camera.h"
#include "pipeline/render/context.h"
#include "pipeline/render/palette.h"
#include "pipeline/render/render_options.h"

namespace partasm::pipeline {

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
