// Canonical part frames: area-weighted centroid and principal axes of a part's triangles
// (CGAL::linear_least_squares_fitting_3), with deterministic axis order and signs.
//
// Axis 1 has the largest variance, axis 3 the smallest; the frame is right-handed. Signs: the
// area-weighted third moment along an axis decides its sign (positive skew); symmetric axes
// (|third moment| below a tolerance) follow the tie rule of docs/geometry.md. Equal variances
// (cubes, spheres, square rods and panels) make the axes inside the degenerate subspace a
// deterministic choice derived from the local frame. Symmetric parts therefore get a frame
// that is valid and reproducible for the same input, but a rigidly moved copy may get a
// frame that differs by a symmetry of the part (docs/geometry.md, "Symmetric parts").
#pragma once

#include <Eigen/Core>

#include "io/scene.h"

namespace partasm::pipeline {

/// How the area covariance of the triangles is assembled. Both give the same integrals (to
/// rounding); `closed_form` is one allocation-free pass, `cgal` calls
/// CGAL::linear_least_squares_fitting_3 (Dimension_tag<2>), which allocates per triangle and
/// took ~35 % of the whole sampling stage (docs/benchmarks.md, "## Geometry stages").
enum class FrameCovariance { closed_form, cgal };

struct CanonicalFrameOptions {
    FrameCovariance covariance = FrameCovariance::closed_form;
    /// Two variances count as equal when they differ by less than this fraction of the
    /// larger one.
    double variance_tie = 1e-3;
    /// An axis counts as symmetric when |third moment| < this * (standard deviation)^3 along it
    /// (the third moment and variance are area-weighted means).
    double skew_tie = 1e-3;
};

struct CanonicalFrame {
    /// 4x4 rigid transform canonical -> part local (Part::mesh frame): columns 0..2 are the
    /// axes in local coordinates (det +1), column 3 the area-weighted centroid. File units.
    Eigen::Matrix4d canonical_to_local = Eigen::Matrix4d::Identity();
    /// Full bounding-box extents of the part's vertices along the three axes (file units);
    /// the box need not be centred at the canonical origin.
    Eigen::Vector3d extents = Eigen::Vector3d::Zero();
    /// Area-weighted variance along each axis (file units squared), decreasing.
    Eigen::Vector3d variances = Eigen::Vector3d::Zero();
    /// Whether axes k and k+1 had (near-)equal variance (index 0: axes 1-2, index 1: axes 2-3).
    bool variance_tie[2] = {false, false};

    /// The inverse: part local -> canonical.
    Eigen::Matrix4d local_to_canonical() const;
};

/// Fits the canonical frame of a mesh from its triangles (degenerate triangles carry no area
/// and are ignored). Throws Error(geometry) "zero surface area" when the mesh has no area.
CanonicalFrame fit_canonical_frame(const io::Mesh& mesh, const CanonicalFrameOptions& options = {});

/// Maps points (N x 3, part local frame) into the canonical frame: rows of the result are
/// local_to_canonical applied to each row. `normals` variant rotates only.
io::MatrixX3f to_canonical_points(const CanonicalFrame& frame, const io::MatrixX3f& local_points);
io::MatrixX3f to_canonical_normals(const CanonicalFrame& frame, const io::MatrixX3f& local_normals);

}  // namespace partasm::pipeline
