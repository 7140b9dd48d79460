// Closed, outward-oriented triangle-mesh primitives for the furniture generator.
#include "pipeline/synth/primitives.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace partasm::pipeline::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Builder {
    std::vector<Vec3> v;
    std::vector<std::array<std::uint32_t, 3>> f;

    std::uint32_t add(const Vec3& p) {
        v.push_back(p);
        return static_cast<std::uint32_t>(v.size() - 1);
    }
    void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) { f.push_back({a, b, c}); }
    void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
        tri(a, b, c);
        tri(a, c, d);
    }

    io::Mesh finish() const {
        double vol = 0.0;
        for (const auto& t : f) vol += v[t[0]].dot(v[t[1]].cross(v[t[2]]));
        const bool flip = vol < 0.0;
        io::Mesh m;
        m.positions.resize(static_cast<Eigen::Index>(v.size()), 3);
        for (std::size_t i = 0; i < v.size(); ++i)
            m.positions.row(static_cast<Eigen::Index>(i)) = v[i].cast<float>().transpose();
        m.triangles.resize(static_cast<Eigen::Index>(f.size()), 3);
        for (std::size_t i = 0; i < f.size(); ++i) {
            const auto r = static_cast<Eigen::Index>(i);
            m.triangles(r, 0) = f[i][0];
            m.triangles(r, 1) = flip ? f[i][2] : f[i][1];
            m.triangles(r, 2) = flip ? f[i][1] : f[i][2];
        }
        return m;
    }
};

Ring circle_ring(double rx, double rz, double y, int segments) {
    Ring r;
    r.reserve(static_cast<std::size_t>(segments));
    for (int i = 0; i < segments; ++i) {
        const double a = 2.0 * kPi * i / segments;
        r.emplace_back(rx * std::cos(a), y, rz * std::sin(a));
    }
    return r;
}

}  // namespace

io::Mesh mesh_from_rings(const std::vector<Ring>& rings, bool closed_loop) {
    PARTASM_ASSERT(rings.size() >= 2, "mesh_from_rings: need at least two rings");
    std::size_t n = 0;
    for (const Ring& r : rings) n = std::max(n, r.size());
    PARTASM_ASSERT(n >= 3, "mesh_from_rings: rings need >= 3 points");
    for (std::size_t i = 0; i < rings.size(); ++i) {
        const bool end = i == 0 || i + 1 == rings.size();
        PARTASM_ASSERT(rings[i].size() == n || (end && !closed_loop && rings[i].size() == 1),
                       "mesh_from_rings: ring sizes differ");
    }
    Builder b;
    std::vector<std::vector<std::uint32_t>> idx(rings.size());
    for (std::size_t i = 0; i < rings.size(); ++i)
        for (const Vec3& p : rings[i]) idx[i].push_back(b.add(p));
    const std::size_t count = closed_loop ? rings.size() : rings.size() - 1;
    for (std::size_t i = 0; i < count; ++i) {
        const auto& a = idx[i];
        const auto& c = idx[(i + 1) % rings.size()];
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t k1 = (k + 1) % n;
            if (a.size() == 1)
                b.tri(a[0], c[k1], c[k]);
            else if (c.size() == 1)
                b.tri(a[k], a[k1], c[0]);
            else
                b.quad(a[k], a[k1], c[k1], c[k]);
        }
    }
    if (!closed_loop) {
        auto cap = [&](std::size_t ring, bool first) {
            if (idx[ring].size() == 1) return;
            Vec3 centre = Vec3::Zero();
            for (const Vec3& p : rings[ring]) centre += p;
            const std::uint32_t c = b.add(centre / static_cast<double>(n));
            for (std::size_t k = 0; k < n; ++k) {
                const std::uint32_t p0 = idx[ring][k], p1 = idx[ring][(k + 1) % n];
                if (first)
                    b.tri(c, p1, p0);
                else
                    b.tri(c, p0, p1);
            }
        };
        cap(0, true);
        cap(rings.size() - 1, false);
    }
    return b.finish();
}

io::Mesh make_box(const Vec3& size) {
    const Vec3 h = 0.5 * size;
    Builder b;
    for (int i = 0; i < 8; ++i)
        b.add(Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
    // Faces as CCW quads seen from outside; finish() double-checks the orientation.
    b.quad(0, 4, 6, 2);  // -x
    b.quad(1, 3, 7, 5);  // +x
    b.quad(0, 1, 5, 4);  // -y
    b.quad(2, 6, 7, 3);  // +y
    b.quad(0, 2, 3, 1);  // -z
    b.quad(4, 5, 7, 6);  // +z
    return b.finish();
}

io::Mesh make_rounded_box(const Vec3& size, double corner, double bevel, int corner_segments,
                          int bevel_segments) {
    const Vec3 h = 0.5 * size;
    corner = std::clamp(corner, 0.0, 0.49 * std::min(size.x(), size.z()));
    if (corner <= 1e-5) return make_box(size);
    bevel = std::clamp(bevel, 0.0, std::min(0.8 * corner, 0.45 * size.y()));
    if (bevel < 1e-5) bevel_segments = 0;
    corner_segments = std::max(corner_segments, 1);
    const double cx = h.x() - corner, cz = h.z() - corner;
    auto ring = [&](double inset, double y) {
        Ring r;
        const double rad = corner - inset;
        const double ccx[4] = {cx, -cx, -cx, cx}, ccz[4] = {cz, cz, -cz, -cz};
        for (int q = 0; q < 4; ++q)
            for (int s = 0; s <= corner_segments; ++s) {
                const double a = 0.5 * kPi * (q + static_cast<double>(s) / corner_segments);
                r.emplace_back(ccx[q] + rad * std::cos(a), y, ccz[q] + rad * std::sin(a));
            }
        return r;
    };
    std::vector<Ring> rings;
    for (int s = bevel_segments; s >= 1; --s) {  // bottom bevel, from the bottom face up
        const double phi = 0.5 * kPi * s / bevel_segments;
        rings.push_back(
            ring(bevel * (1.0 - std::cos(phi)), -h.y() + bevel * (1.0 - std::sin(phi))));
    }
    rings.push_back(ring(0.0, -h.y() + bevel));
    rings.push_back(ring(0.0, h.y() - bevel));
    for (int s = 1; s <= bevel_segments; ++s) {
        const double phi = 0.5 * kPi * s / bevel_segments;
        rings.push_back(ring(bevel * (1.0 - std::cos(phi)), h.y() - bevel + bevel * std::sin(phi)));
    }
    return mesh_from_rings(rings, false);
}

io::Mesh make_bent_board(double width, double height, double thickness, double sagitta,
                         int segments) {
    PARTASM_ASSERT(width > 0 && height > 0 && thickness > 0 && sagitta > 0 && segments >= 2,
                   "make_bent_board: sizes must be positive, segments >= 2");
    // The mid-surface's radius from its chord and sagitta; the circle's centre lies in front.
    const double R = (0.25 * width * width + sagitta * sagitta) / (2.0 * sagitta);
    PARTASM_ASSERT(R > 0.5 * thickness, "make_bent_board: bent tighter than it is thick");
    const double alpha = std::asin(std::min(1.0, 0.5 * width / R));
    const double zc = R + 0.5 * thickness;
    std::vector<Ring> rings;
    for (int i = 0; i <= segments; ++i) {
        const double phi = -alpha + 2.0 * alpha * i / segments;
        const double sp = std::sin(phi), cp = std::cos(phi);
        const double ro = R + 0.5 * thickness, ri = R - 0.5 * thickness;
        rings.push_back({Vec3(ro * sp, 0, zc - ro * cp), Vec3(ro * sp, height, zc - ro * cp),
                         Vec3(ri * sp, height, zc - ri * cp), Vec3(ri * sp, 0, zc - ri * cp)});
    }
    return mesh_from_rings(rings, false);
}

io::Mesh make_bent_rail(double length, double height, double width, double sagitta, int segments) {
    PARTASM_ASSERT(length > 0 && height > 0 && width > 0 && sagitta > 0 && segments >= 2,
                   "make_bent_rail: sizes must be positive, segments >= 2");
    const double R = (0.25 * length * length + sagitta * sagitta) / (2.0 * sagitta);
    const double ro = R + 0.5 * width, ri = R - 0.5 * width, hl = 0.5 * length;
    PARTASM_ASSERT(ri > hl, "make_bent_rail: bent too tightly for square ends");
    const double zc = ro;  // the outer apex at z = 0
    const double phi_end = std::asin(hl / ro);
    std::vector<Ring> rings;
    const auto ring = [&](double xo, double zo, double xi, double zi) {
        rings.push_back(
            {Vec3(xo, 0, zo), Vec3(xo, height, zo), Vec3(xi, height, zi), Vec3(xi, 0, zi)});
    };
    // The end rings lie in the planes x = -+length/2; the rings between them are radial, at
    // angles inside the outer surface's ends (so inside the inner surface's too).
    const double zo_end = zc - std::sqrt(ro * ro - hl * hl),
                 zi_end = zc - std::sqrt(ri * ri - hl * hl);
    ring(-hl, zo_end, -hl, zi_end);
    for (int i = 1; i < segments; ++i) {
        const double phi = -phi_end + 2.0 * phi_end * i / segments;
        const double sp = std::sin(phi), cp = std::cos(phi);
        ring(ro * sp, zc - ro * cp, ri * sp, zc - ri * cp);
    }
    ring(hl, zo_end, hl, zi_end);
    return mesh_from_rings(rings, false);
}

io::Mesh make_board_with_hole(const Vec3& size, const Vec2& hole, const Vec2& hole_centre,
                              int segments) {
    const double hx = 0.5 * size.x(), hy = 0.5 * size.y(), hz = 0.5 * size.z();
    const double r = 0.5 * std::min(hole.x(), hole.y()), a = 0.5 * std::max(hole.x(), hole.y()) - r;
    const bool along_x = hole.x() >= hole.y();
    const Vec2 c = hole_centre;
    PARTASM_ASSERT(segments >= 8 && r > 0.0, "make_board_with_hole: bad hole or segments");
    PARTASM_ASSERT(std::abs(c.x()) + 0.5 * hole.x() < hx && std::abs(c.y()) + 0.5 * hole.y() < hy,
                   "make_board_with_hole: the hole must lie inside the board");
    // Directions from the hole's centre: `segments` evenly spaced, and the four corners', so that
    // the outer ring is the exact rectangle.
    constexpr double kTwoPi = 6.28318530717958647692;
    std::vector<double> angles;
    for (int k = 0; k < segments; ++k) angles.push_back(kTwoPi * k / segments);
    for (const double sx : {-1.0, 1.0})
        for (const double sy : {-1.0, 1.0}) {
            double t = std::atan2(sy * hy - c.y(), sx * hx - c.x());
            if (t < 0) t += kTwoPi;
            angles.push_back(t);
        }
    std::sort(angles.begin(), angles.end());
    angles.erase(std::unique(angles.begin(), angles.end(),
                             [](double u, double v) { return std::abs(u - v) < 1e-9; }),
                 angles.end());
    // Where a ray from the centre leaves the rectangle, and the stadium (convex: bisection on
    // its distance to the core segment).
    auto outer = [&](const Vec2& d) {
        double t = std::numeric_limits<double>::infinity();
        if (d.x() > 1e-12) t = std::min(t, (hx - c.x()) / d.x());
        if (d.x() < -1e-12) t = std::min(t, (-hx - c.x()) / d.x());
        if (d.y() > 1e-12) t = std::min(t, (hy - c.y()) / d.y());
        if (d.y() < -1e-12) t = std::min(t, (-hy - c.y()) / d.y());
        return Vec2(c + t * d);
    };
    auto inner = [&](const Vec2& d) {
        auto inside = [&](double t) {
            const Vec2 q = t * d;  // relative to the centre
            const double u = along_x ? q.x() : q.y(), v = along_x ? q.y() : q.x();
            const double du = std::max(std::abs(u) - a, 0.0);
            return du * du + v * v <= r * r;
        };
        double lo = 0.0, hi = a + r;
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (lo + hi);
            (inside(mid) ? lo : hi) = mid;
        }
        return Vec2(c + lo * d);
    };
    Ring ot, it, ib, ob;
    for (const double t : angles) {
        const Vec2 d(std::cos(t), std::sin(t));
        const Vec2 o = outer(d), i = inner(d);
        ot.emplace_back(o.x(), o.y(), hz), it.emplace_back(i.x(), i.y(), hz);
        ib.emplace_back(i.x(), i.y(), -hz), ob.emplace_back(o.x(), o.y(), -hz);
    }
    return mesh_from_rings({ot, it, ib, ob}, true);
}

io::Mesh make_tapered_cylinder(double rx, double rz, double height, double top_scale,
                               int segments) {
    std::vector<Ring> rings{circle_ring(rx, rz, 0.0, segments),
                            circle_ring(rx * top_scale, rz * top_scale, height, segments)};
    return mesh_from_rings(rings, false);
}

io::Mesh make_tapered_square(double bottom_side, double top_side, double height) {
    auto sq = [](double s, double y) {
        const double e = 0.5 * s;
        return Ring{Vec3(e, y, e), Vec3(-e, y, e), Vec3(-e, y, -e), Vec3(e, y, -e)};
    };
    return mesh_from_rings({sq(bottom_side, 0.0), sq(top_side, height)}, false);
}

io::Mesh make_lathe_solid(const std::vector<Vec2>& profile, int segments) {
    PARTASM_ASSERT(profile.size() >= 3, "make_lathe_solid: profile too short");
    std::vector<Ring> rings;
    for (std::size_t i = 0; i < profile.size(); ++i) {
        const bool pole = i == 0 || i + 1 == profile.size();
        if (pole)
            rings.push_back(Ring{Vec3(0.0, profile[i].y(), 0.0)});
        else
            rings.push_back(circle_ring(profile[i].x(), profile[i].x(), profile[i].y(), segments));
    }
    return mesh_from_rings(rings, false);
}

io::Mesh make_lathe_ring(const std::vector<Vec2>& profile, int segments) {
    std::vector<Ring> rings;
    for (const Vec2& p : profile) rings.push_back(circle_ring(p.x(), p.x(), p.y(), segments));
    return mesh_from_rings(rings, true);
}

io::Mesh make_sphere(double r, int segments, int stacks) {
    std::vector<Vec2> profile;
    for (int i = 0; i <= stacks; ++i) {
        const double phi = -0.5 * kPi + kPi * i / stacks;
        profile.emplace_back(i == 0 || i == stacks ? 0.0 : r * std::cos(phi), r * std::sin(phi));
    }
    return make_lathe_solid(profile, segments);
}

io::Mesh make_capsule(double r, double length, int segments, int stacks) {
    std::vector<Vec2> profile;
    const int half = std::max(stacks / 2, 2);
    for (int i = 0; i <= half; ++i) {
        const double phi = -0.5 * kPi + 0.5 * kPi * i / half;
        profile.emplace_back(i == 0 ? 0.0 : r * std::cos(phi), -0.5 * length + r * std::sin(phi));
    }
    for (int i = 0; i <= half; ++i) {
        const double phi = 0.5 * kPi * i / half;
        profile.emplace_back(i == half ? 0.0 : r * std::cos(phi), 0.5 * length + r * std::sin(phi));
    }
    return make_lathe_solid(profile, segments);
}

io::Mesh make_torus(double major, double minor, int major_segments, int minor_segments) {
    std::vector<Ring> rings;
    for (int i = 0; i < major_segments; ++i) {
        const double a = 2.0 * kPi * i / major_segments;
        const Vec3 u(std::cos(a), 0.0, std::sin(a));
        Ring ring;
        for (int k = 0; k < minor_segments; ++k) {
            const double t = 2.0 * kPi * k / minor_segments;
            ring.push_back(major * u + minor * (std::cos(t) * u + std::sin(t) * Vec3::UnitY()));
        }
        rings.push_back(std::move(ring));
    }
    return mesh_from_rings(rings, true);
}

io::Mesh make_swept_tube(const std::vector<Vec3>& path, const Vec3& plane_normal, double r,
                         int segments) {
    PARTASM_ASSERT(path.size() >= 2, "make_swept_tube: path too short");
    const Vec3 b = plane_normal.normalized();
    std::vector<Ring> rings;
    for (std::size_t i = 0; i < path.size(); ++i) {
        Vec3 t = Vec3::Zero();
        if (i > 0) t += (path[i] - path[i - 1]).normalized();
        if (i + 1 < path.size()) t += (path[i + 1] - path[i]).normalized();
        t.normalize();
        const Vec3 n = b.cross(t).normalized();
        Ring ring;
        for (int k = 0; k < segments; ++k) {
            const double a = 2.0 * kPi * k / segments;
            ring.push_back(path[i] + r * (std::cos(a) * n + std::sin(a) * b));
        }
        rings.push_back(std::move(ring));
    }
    return mesh_from_rings(rings, false);
}

std::vector<Vec3> round_corners(const std::vector<Vec3>& path, double radius, int steps) {
    if (path.size() < 3 || radius <= 0.0) return path;
    std::vector<Vec3> out{path.front()};
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
        const Vec3 d0 = (path[i] - path[i - 1]), d1 = (path[i + 1] - path[i]);
        const double l0 = d0.norm(), l1 = d1.norm();
        const Vec3 u0 = d0 / l0, u1 = d1 / l1;
        const double cos_turn = std::clamp(u0.dot(u1), -1.0, 1.0);
        const double turn = std::acos(cos_turn);
        if (turn < 1e-6) {
            out.push_back(path[i]);
            continue;
        }
        // Tangent length of a fillet of radius rr for a turn angle `turn`.
        double rr = radius;
        double tl = rr * std::tan(0.5 * turn);
        const double max_tl = 0.5 * std::min(l0, l1);
        if (tl > max_tl) {
            tl = max_tl;
            rr = tl / std::tan(0.5 * turn);
        }
        const Vec3 a = path[i] - u0 * tl;
        const Vec3 bisector = (u1 - u0).normalized();
        const Vec3 centre = path[i] + bisector * (rr / std::cos(0.5 * turn));
        const Vec3 ra = a - centre;
        const Vec3 axis = u0.cross(u1).normalized();
        for (int s = 0; s <= steps; ++s) {
            const double ang = turn * s / steps;
            out.push_back(centre + Eigen::AngleAxisd(ang, axis) * ra);
        }
    }
    out.push_back(path.back());
    return out;
}

}  // namespace partasm::pipeline::synth
