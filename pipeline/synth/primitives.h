// Closed triangle-mesh primitives for the procedural furniture generator (pipeline/synth).
//
// Every function returns a closed (every edge shared by exactly two triangles), consistently
// oriented mesh (counter-clockwise seen from outside, positive signed volume) in metres, in a
// construction frame stated per function. Tessellation counts are parameters so that data sets
// mix densities. Angular tessellations put a vertex at angle 0 (the +X axis, or the first
// cross-section axis) and, when `segments` is a multiple of 4, on every axis direction, so that
// flat faces placed at radius r touch the polygon exactly instead of leaving a gap.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "io/scene.h"

namespace partasm::pipeline::synth {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

/// A ring of a tube: n >= 3 points in order, or exactly 1 point (an apex closing the tube).
using Ring = std::vector<Vec3>;

/// Skins consecutive rings with quads. Rings must have equal size, except that the first and
/// the last may be single apex points. `closed_loop`: the last ring connects back to the first
/// (torus topology; no apex allowed). Otherwise open ends get a flat triangle fan around the
/// ring centroid (the ring must be star-shaped around it). The orientation is fixed at the end
/// so that the signed volume is positive.
io::Mesh mesh_from_rings(const std::vector<Ring>& rings, bool closed_loop);

/// Axis-aligned box centred at the origin, size sx x sy x sz (metres).
io::Mesh make_box(const Vec3& size);

/// Box centred at the origin with rounded vertical edges (radius `corner`) and rounded top and
/// bottom edges (radius `bevel` < corner, `bevel_segments` steps; 0 bevel: sharp).
/// `corner_segments` steps per quarter circle (>= 1).
io::Mesh make_rounded_box(const Vec3& size, double corner, double bevel, int corner_segments,
                          int bevel_segments);

/// A board centred at the origin, `size` x (width) by y (height) by z (thickness), cut through
/// along Z by a stadium-shaped hole (a hand hole or cable slot): `hole` = (length along x, height
/// along y), centred at `hole_centre` (x, y) in the board's face, which it must lie strictly
/// inside. The outline stays the exact rectangle (its corners are vertices); `segments` (>= 8)
/// directions from the hole's centre, plus the four corners, make the rings.
io::Mesh make_board_with_hole(const Vec3& size, const Vec2& hole, const Vec2& hole_centre,
                              int segments);

/// A board of thickness `thickness` bent about the vertical: its mid-surface a circular arc of
/// chord `width` (along X, centred on x = 0) bowed `sagitta` > 0 towards -Z, from y = 0 to
/// y = `height`. The back of the bow's apex lies at z = 0 and everything else in front of it
/// (z from 0 to about thickness + sagitta): a bent plywood chair back. `segments` (>= 2) steps
/// along the arc.
io::Mesh make_bent_board(double width, double height, double thickness, double sagitta,
                         int segments);

/// A rail of width `width` bent about the vertical like make_bent_board (its mid-surface a
/// circular arc bowed `sagitta` > 0 towards -Z, the back of the apex at z = 0, from y = 0 to
/// y = `height`), but with square ends: the end faces are the planes x = +-length/2, so that a
/// rail meets a flat post or panel face to face. A curved chair arm rest (laid along Z, bowed
/// outwards). `segments` (>= 2) steps along the arc; the bow must be gentle enough for the
/// inner surface to reach both ends.
io::Mesh make_bent_rail(double length, double height, double width, double sagitta, int segments);

/// Solid along +Y from y = 0 to y = height whose cross-section is an ellipse with radii
/// (rx, rz) at the bottom, scaled linearly to `top_scale` at the top (1: cylinder, <1: tapered
/// leg or frustum). `segments` around.
io::Mesh make_tapered_cylinder(double rx, double rz, double height, double top_scale, int segments);

/// Square-section leg along +Y from y = 0 to `height`, side `bottom_side` at the bottom and
/// `top_side` at the top, centred on the Y axis.
io::Mesh make_tapered_square(double bottom_side, double top_side, double height);

/// Sphere-like solid of revolution about +Y from a profile of (radius, y) points whose first
/// and last radius are 0 (the poles); e.g. bulbs, knobs, vases. `segments` around.
io::Mesh make_lathe_solid(const std::vector<Vec2>& profile, int segments);

/// Solid of revolution about +Y from a closed profile polygon of (radius > 0, y) points
/// (torus topology): shade shells, rings, discs with a hole. `segments` around.
io::Mesh make_lathe_ring(const std::vector<Vec2>& profile, int segments);

/// Sphere of radius r centred at the origin, poles on +-Y.
io::Mesh make_sphere(double r, int segments, int stacks);

/// Capsule along +Y centred at the origin: cylinder of length `length` between hemispheres.
io::Mesh make_capsule(double r, double length, int segments, int stacks);

/// Torus in the XZ plane centred at the origin: centre-line radius R, tube radius r.
io::Mesh make_torus(double major, double minor, int major_segments, int minor_segments);

/// A tube of circular cross-section (radius r, `segments` around) swept along a planar
/// polyline `path` whose plane has unit normal `plane_normal`; the cross-section's first
/// vertex points along the in-plane normal (plane_normal x tangent). Open ends are flat caps
/// perpendicular to the end segments. Sharp corners should be rounded beforehand
/// (round_corners).
io::Mesh make_swept_tube(const std::vector<Vec3>& path, const Vec3& plane_normal, double r,
                         int segments);

/// Replaces each interior corner of a polyline by a circular arc of radius `radius`
/// (`steps` segments), clamped to half of the adjacent segment lengths.
std::vector<Vec3> round_corners(const std::vector<Vec3>& path, double radius, int steps);

}  // namespace partasm::pipeline::synth
