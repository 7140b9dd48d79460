// The renderer's camera: fitted to a scene's bounds from a named view, and the projection of
// scene points to pixels (for overlays drawn on rendered images). No GL context needed.
#pragma once

#include <Eigen/Core>

#include "io/scene.h"
#include "pipeline/render/render_options.h"

namespace partasm::pipeline {

/// A fitted camera: right-handed view space (camera looks along -Z, +Y up in the image), GL
/// clip space. Matrices are 4x4, column vectors: clip = projection * view * world.
struct Camera {
    Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        ///< scene frame -> view space
    Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  ///< view space -> clip space
    Eigen::Vector3d eye = Eigen::Vector3d::Zero();             ///< scene frame
    double near_plane = 0.1;                                   ///< view-space distances, file units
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

}  // namespace partasm::pipeline
