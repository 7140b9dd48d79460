// Small scenes built in code for tests: boxes, a two-box assembly, a simple chair.
#pragma once

#include <Eigen/Core>

#include "io/scene.h"

namespace partasm::test {

/// Closed box centred at the origin, 12 triangles, outward winding, 24 vertices with face
/// normals (each face its own 4 vertices). size: full extents along x, y, z.
io::Mesh make_box(const Eigen::Vector3f& size);

/// Rigid transform from a rotation (axis-angle, radians) and a translation.
Eigen::Matrix4d make_transform(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t);

/// A chair of 4 legs, a seat and a back (6 parts, legs exact copies), +Y up, metres, with two
/// materials; names leg_0..leg_3, seat, back.
io::Scene make_chair_scene();

}  // namespace partasm::test
