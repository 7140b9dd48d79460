// Fitting the renderer's camera to a scene's bounds, and projecting points to pixels.
#include "pipeline/render/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <numbers>

#include "io/error.h"

namespace partasm::pipeline {

namespace {

struct Basis {
    Eigen::Vector3d right, up, front;
};

// right x up = front in every case, so the views are proper rotations.
Basis scene_basis(io::UpAxis up) {
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                          z = Eigen::Vector3d::UnitZ();
    switch (up) {
        case io::UpAxis::y: return {x, y, z};
        case io::UpAxis::z: return {x, z, -y};
        case io::UpAxis::x: return {y, x, -z};
    }
    return {x, y, z};
}

// The direction from the centre towards the eye, and the screen's up, of a named view.
std::pair<Eigen::Vector3d, Eigen::Vector3d> view_direction(View view, const Basis& b) {
    switch (view) {
        case View::iso: {
            const double az = std::numbers::pi / 4, el = std::numbers::pi / 6;
            return {std::cos(el) * (std::cos(az) * b.front + std::sin(az) * b.right) +
                        std::sin(el) * b.up,
                    b.up};
        }
        case View::front: return {b.front, b.up};
        case View::side: return {b.right, b.up};
        case View::top: return {b.up, -b.front};
    }
    return {b.front, b.up};
}

}  // namespace

Camera fit_camera(const io::Bounds& in_bounds, io::UpAxis up_axis, const RenderOptions& options) {
    if (options.width < 1 || options.height < 1)
        throw Error(ErrorKind::usage, "image size must be at least 1 x 1");
    if (!(options.margin >= 0.0 && options.margin < 0.5))
        throw Error(ErrorKind::usage, "margin must be in [0, 0.5)");
    if (!(options.fov_y_degrees > 1.0 && options.fov_y_degrees < 170.0))
        throw Error(ErrorKind::usage, "field of view must be in (1, 170) degrees");
    io::Bounds bounds = in_bounds;
    if (bounds.empty()) bounds.extend(Eigen::Vector3d::Zero());
    double diag = bounds.size().norm();
    if (!(diag > 0.0)) {
        bounds.extend(bounds.center() + Eigen::Vector3d::Constant(0.5));
        bounds.extend(bounds.min - Eigen::Vector3d::Constant(0.5));
        diag = bounds.size().norm();
    }
    const Basis b = scene_basis(up_axis);
    const auto [dir, screen_up] = view_direction(options.view, b);
    const Eigen::Vector3d cz = dir.normalized();
    const Eigen::Vector3d cx = screen_up.cross(cz).normalized();
    const Eigen::Vector3d cy = cz.cross(cx);
    const Eigen::Vector3d c = bounds.center();
    std::array<Eigen::Vector3d, 8> rel;  // corners relative to the centre, camera axes
    for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d p((i & 1) ? bounds.max.x() : bounds.min.x(),
                                (i & 2) ? bounds.max.y() : bounds.min.y(),
                                (i & 4) ? bounds.max.z() : bounds.min.z());
        rel[i] = Eigen::Vector3d((p - c).dot(cx), (p - c).dot(cy), (p - c).dot(cz));
    }
    const double aspect = double(options.width) / double(options.height);
    const double fill = 1.0 - 2.0 * options.margin;

    Camera cam;
    double ox = 0, oy = 0, distance = 0;
    Eigen::Matrix4d proj = Eigen::Matrix4d::Zero();
    if (options.projection == Projection::orthographic) {
        double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300, zmin = 1e300,
               zmax = -1e300;
        for (const auto& r : rel) {
            xmin = std::min(xmin, r.x());
            xmax = std::max(xmax, r.x());
            ymin = std::min(ymin, r.y());
            ymax = std::max(ymax, r.y());
            zmin = std::min(zmin, r.z());
            zmax = std::max(zmax, r.z());
        }
        ox = 0.5 * (xmin + xmax);
        oy = 0.5 * (ymin + ymax);
        const double half_w =
            std::max({0.5 * (xmax - xmin), 0.5 * (ymax - ymin) * aspect, 1e-6 * diag}) / fill;
        const double half_h = half_w / aspect;
        distance = zmax + diag;
        cam.near_plane = 0.5 * diag;
        cam.far_plane = distance - zmin + 0.5 * diag;
        proj(0, 0) = 1.0 / half_w;
        proj(1, 1) = 1.0 / half_h;
        proj(2, 2) = -2.0 / (cam.far_plane - cam.near_plane);
        proj(2, 3) = -(cam.far_plane + cam.near_plane) / (cam.far_plane - cam.near_plane);
        proj(3, 3) = 1.0;
    } else {
        const double ty = std::tan(options.fov_y_degrees * std::numbers::pi / 360.0);
        const double tx = ty * aspect;
        // The distance at which every corner is inside the shrunken frustum, then a lateral
        // shift that centres the projected box; a few rounds converge well enough.
        for (int round = 0; round < 4; ++round) {
            distance = 0;
            for (const auto& r : rel)
                distance = std::max({distance, std::abs(r.x() - ox) / (tx * fill) + r.z(),
                                     std::abs(r.y() - oy) / (ty * fill) + r.z()});
            if (round == 3) break;
            double nx0 = 1e300, nx1 = -1e300, ny0 = 1e300, ny1 = -1e300;
            for (const auto& r : rel) {
                const double depth = std::max(distance - r.z(), 1e-12 * diag);
                nx0 = std::min(nx0, (r.x() - ox) / (depth * tx));
                nx1 = std::max(nx1, (r.x() - ox) / (depth * tx));
                ny0 = std::min(ny0, (r.y() - oy) / (depth * ty));
                ny1 = std::max(ny1, (r.y() - oy) / (depth * ty));
            }
            ox += 0.5 * (nx0 + nx1) * tx * distance;
            oy += 0.5 * (ny0 + ny1) * ty * distance;
        }
        double dmin = 1e300, dmax = 0;
        for (const auto& r : rel) {
            dmin = std::min(dmin, distance - r.z());
            dmax = std::max(dmax, distance - r.z());
        }
        cam.near_plane = std::max(0.5 * dmin, 1e-3 * diag);
        cam.far_plane = dmax * 1.01 + 1e-3 * diag;
        const double f = 1.0 / ty;
        const double n = cam.near_plane, fa = cam.far_plane;
        proj(0, 0) = f / aspect;
        proj(1, 1) = f;
        proj(2, 2) = (fa + n) / (n - fa);
        proj(2, 3) = 2.0 * fa * n / (n - fa);
        proj(3, 2) = -1.0;
    }
    cam.eye = c + ox * cx + oy * cy + distance * cz;
    cam.view.setIdentity();
    cam.view.block<1, 3>(0, 0) = cx.transpose();
    cam.view.block<1, 3>(1, 0) = cy.transpose();
    cam.view.block<1, 3>(2, 0) = cz.transpose();
    cam.view.block<3, 1>(0, 3) = -(cam.view.topLeftCorner<3, 3>() * cam.eye);
    cam.projection = proj;
    return cam;
}

Eigen::Vector2d project_to_pixel(const Camera& camera, const Eigen::Vector3d& point, int width,
                                 int height) {
    const Eigen::Vector4d clip = camera.projection * camera.view * point.homogeneous();
    const double nx = clip.x() / clip.w(), ny = clip.y() / clip.w();
    return {(nx * 0.5 + 0.5) * width, (0.5 - ny * 0.5) * height};
}

}  // namespace partasm::pipeline
