// Lamps: floor lamps (base, stacked pole segments, socket, bulb, shade), desk lamps (base,
// riser, three ball joints and two identical arm segments, socket, bulb, shade) and hanging
// lamps (canopy, chain links or a cord, socket, bulb, shade). Shades are cone, cylinder or
// dome shells with a lip that grips the socket.
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct ShadeShape {
    int type = 0;  // cone cylinder dome
    double rs = 0.02, r_bottom = 0.1, r_top = 0.15, h = 0.2, t = 0.004, lip = 0.006;
    double min_inner = 0.0;
};

/// A shade opening upward from y = 0 to h: a shell whose bottom lip (y in [0, lip]) is an
/// annulus gripping a socket of radius rs.
io::Mesh make_shade(ShadeShape& s, int segs) {
    std::vector<Vec2> outer;
    const int steps = s.type == 2 ? 8 : 1;
    const double rb = s.type == 2 ? s.rs + s.t + 0.015 : s.r_bottom;
    for (int i = 0; i <= steps; ++i) {
        const double u = static_cast<double>(i) / steps;
        if (s.type == 2)
            outer.emplace_back(rb + (s.r_top - rb) * std::sin(0.5 * kPi * u),
                               s.h * (1.0 - std::cos(0.5 * kPi * u)));
        else
            outer.emplace_back(rb + (s.r_top - rb) * u, s.h * u);
    }
    s.min_inner = std::min(rb, s.r_top) - s.t;
    // Closed loop: socket hole (r = rs) -> bottom face -> outer wall up -> rim -> inner wall
    // down -> lip top -> back to the hole.
    std::vector<Vec2> loop{{s.rs, 0.0}};
    for (const Vec2& p : outer) loop.push_back(p);
    for (int i = steps; i >= 0; --i) {
        Vec2 p = outer[static_cast<std::size_t>(i)];
        p.x() -= s.t;
        p.y() = std::max(p.y(), s.lip);
        if (i == steps) p.y() = s.h;
        if (i < steps && p.y() <= s.lip && i > 0) continue;
        loop.push_back(p);
    }
    loop.emplace_back(s.rs, s.lip);
    return make_lathe_ring(loop, segs);
}

/// A bulb standing on y = 0 (its neck), height = its length.
io::Mesh make_bulb(double rb, double lb, int segs, int stacks) {
    const double rn = 0.5 * rb, cy = lb - rb;
    std::vector<Vec2> p{{0.0, 0.0}, {rn, 0.0}, {rn, 0.2 * lb}};
    for (int i = 0; i < stacks; ++i) {  // the top pole closes the sphere at +90 degrees
        const double phi = (-70.0 + 160.0 * i / stacks) * kPi / 180.0;
        p.emplace_back(rb * std::cos(phi), cy + rb * std::sin(phi));
    }
    p.emplace_back(0.0, lb);
    return make_lathe_solid(p, segs);
}

const std::string kBasePath = "lamp/lamp_base", kBodyPath = "lamp/lamp_body",
                  kHeadPath = "lamp/lamp_head";

/// The head's meshes, opening upward: socket (height hs) on which the bulb stands and whose
/// side the shade's lip grips at lip_in above the socket's bottom.
struct LampHead {
    ShadeShape sh;
    io::Mesh shade_up, socket, bulb_up;
    double hs = 0.0, lip_in = 0.0;
};

LampHead make_lamp_head(ShapeBuilder& b, Rng& rng, int kind) {
    LampHead head;
    ShadeShape& sh = head.sh;
    sh.type = rng.integer(0, 2);
    static const char* shades[] = {"cone", "cylinder", "dome"};
    b.feature("shade", shades[sh.type]);
    const double scale = kind == 0 ? 1.4 : kind == 1 ? 0.6 : 1.2;
    sh.rs = rng.uniform(0.016, 0.024);
    sh.t = rng.uniform(0.002, 0.005);
    sh.lip = rng.uniform(0.004, 0.008);
    sh.h = scale * rng.uniform(0.12, 0.22);
    const double r0 = scale * rng.uniform(0.07, 0.12);
    const double r1 = scale * rng.uniform(0.09, 0.18);
    // Floor lamps open upward, the others downward: wide end at the opening.
    sh.r_bottom = sh.type == 1 ? r0 : std::min(r0, r1);
    sh.r_top = sh.type == 1 ? r0 : std::max(r0, r1) + 0.02;
    sh.r_bottom = std::max(sh.r_bottom, sh.rs + sh.t + 0.02);
    const int segs = segments(rng, 16, 48, 4);
    head.shade_up = make_shade(sh, segs);
    const double hs = head.hs = rng.uniform(0.03, 0.05);
    head.socket = make_tapered_cylinder(sh.rs, sh.rs, hs, 1.0, segs);
    const double rb = std::min(rng.uniform(0.025, 0.035), 0.8 * sh.min_inner);
    const double lb = std::min(rb * rng.uniform(2.6, 3.2), 0.9 * (sh.h - hs));
    head.bulb_up =
        make_bulb(rb, std::max(lb, 2.6 * rb), segments(rng, 12, 24, 4), rng.integer(6, 10));
    head.lip_in = rng.uniform(0.0, hs - sh.lip);  // lip position along the socket
    return head;
}

/// Ranges a lamp base is drawn from: a disc (with probability disc_chance) or a rounded box.
struct LampBaseRanges {
    double disc_chance, height_lo, height_hi, radius_lo, radius_hi;
    int max_segments;
    double max_corner;
};
constexpr LampBaseRanges kFloorBase{0.7, 0.02, 0.05, 0.12, 0.2, 48, 0.04};
constexpr LampBaseRanges kDeskBase{0.6, 0.015, 0.04, 0.07, 0.11, 40, 0.03};

/// A base standing on y = 0; returns the part, its height in `height`.
int add_lamp_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const LampBaseRanges& r,
                  double* height) {
    const bool disc = rng.chance(r.disc_chance);
    b.feature("base", disc ? "disc" : "box");
    const double hbase = *height = rng.uniform(r.height_lo, r.height_hi);
    const double base_r = rng.uniform(r.radius_lo, r.radius_hi);
    const io::Mesh base_mesh =
        disc ? make_tapered_cylinder(base_r, base_r, hbase, 1.0,
                                     segments(rng, 16, r.max_segments, 4))
             : make_rounded_box(Vec3(2 * base_r, hbase, 2 * base_r * rng.uniform(0.8, 1.2)),
                                rng.uniform(0.0, r.max_corner), 0.0, 3, 0);
    return b.add("lamp_base", kBasePath, base_mesh, at(0, disc ? 0.0 : 0.5 * hbase, 0), pal.metal);
}

/// Base, one to three stacked pole segments, head opening upward on top.
void add_floor_lamp(ShapeBuilder& b, const Palette& pal, Rng& rng, const LampHead& head) {
    double hbase = 0.0;
    const int base = add_lamp_base(b, pal, rng, kFloorBase, &hbase);
    const int n = rng.integer(1, 3);
    const double len = rng.uniform(1.1, 1.5) / n, rp = rng.uniform(0.008, 0.015);
    std::vector<Affine> where;
    for (int k = 0; k < n; ++k) where.push_back(at(0, hbase + k * len, 0));
    const auto poles = b.add_copies(
        "pole", kBodyPath, make_tapered_cylinder(rp, rp, len, 1.0, segments(rng, 8, 20, 4)), where,
        pal.metal);
    b.contact(poles[0], base);
    for (int k = 1; k < n; ++k)
        b.contact(poles[static_cast<std::size_t>(k - 1)], poles[static_cast<std::size_t>(k)]);
    const double ys = hbase + n * len;
    const int sock = b.add("socket", kHeadPath, head.socket, at(0, ys, 0), pal.metal);
    b.contact(sock, poles.back());
    const int bulb = b.add("bulb", kHeadPath, head.bulb_up, at(0, ys + head.hs, 0), pal.light);
    b.contact(bulb, sock);
    const int shade =
        b.add("shade", kHeadPath, head.shade_up, at(0, ys + head.lip_in, 0), pal.fabric);
    b.contact(shade, sock);
}

/// The head turned to open downward (desk and hanging lamps).
struct DownHead {
    explicit DownHead(const LampHead& h)
        : head(h),
          shade(transformed(h.shade_up, rot(Vec3::UnitX(), kPi))),
          bulb(transformed(h.bulb_up, rot(Vec3::UnitX(), kPi))) {}
    const LampHead& head;
    io::Mesh shade, bulb;
};

/// Adds socket, bulb and shade hanging from `socket_top`; returns the socket.
int add_down_head(ShapeBuilder& b, const Palette& pal, const DownHead& d, const Vec3& socket_top) {
    // Head frame: socket from y = -hs to 0, shade top (lip) at -(hs - sh.lip - lip_in).
    const double hs = d.head.hs;
    const double x = socket_top.x(), y = socket_top.y(), z = socket_top.z();
    const int sock = b.add("socket", kHeadPath, d.head.socket, at(x, y - hs, z), pal.metal);
    const int bulb = b.add("bulb", kHeadPath, d.bulb, at(x, y - hs, z), pal.light);
    const int shade = b.add("shade", kHeadPath, d.shade,
                            at(x, y - hs + d.head.sh.lip + d.head.lip_in, z), pal.fabric);
    b.contact(bulb, sock);
    b.contact(shade, sock);
    return sock;
}

/// Base, riser, three ball joints and two identical arm segments, head hanging from the last joint.
void add_desk_lamp(ShapeBuilder& b, const Palette& pal, Rng& rng, const DownHead& head) {
    const ShadeShape& sh = head.head.sh;
    const double hs = head.head.hs, lip_in = head.head.lip_in;
    double hbase = 0.0;
    const int base = add_lamp_base(b, pal, rng, kDeskBase, &hbase);
    // Joints smaller than the socket, which they would otherwise match in size.
    const double rj = std::min(rng.uniform(0.012, 0.02), 0.7 * sh.rs),
                 ra = rng.uniform(0.35, 0.5) * rj;
    // Arm angles from +Y toward +Z; the arms' end discs on the middle joint stay apart.
    const double a0 = rng.uniform(-0.2, 0.4), a1 = std::min(rng.uniform(1.9, 2.3), a0 + 2.05);
    // Arms long enough that the shade hangs clear of the riser.
    const double reach = std::max(sh.r_bottom, sh.r_top) + rj + 0.03;
    const double la =
        std::max(rng.uniform(0.2, 0.35), reach / (std::sin(a0) + std::sin(a1)) - 2 * rj);
    const Vec3 d0(0, std::cos(a0), std::sin(a0)), d1(0, std::cos(a1), std::sin(a1));
    const Vec3 c0 = Vec3::Zero(), c1 = c0 + (2 * rj + la) * d0, c2 = c1 + (2 * rj + la) * d1;
    // Riser tall enough that the shade clears the base.
    const double below = -(c2.y() - rj - hs + sh.lip + lip_in - sh.h);  // shade bottom below c0
    double hp = rng.uniform(0.04, 0.12);
    hp = std::max(hp, below + 0.04 - rj);
    const double rp = rng.uniform(0.5, 0.9) * rj;
    const int post =
        b.add("riser", kBodyPath, make_tapered_cylinder(rp, rp, hp, 1.0, segments(rng, 8, 20, 4)),
              at(0, hbase, 0), pal.metal);
    b.contact(post, base);
    const Vec3 o(0, hbase + hp + rj, 0);
    const io::Mesh joint = make_sphere(rj, segments(rng, 16, 24, 4), rng.integer(12, 16));
    const auto joints = b.add_copies(
        "joint", kBodyPath, joint,
        {at(0, o.y(), 0), at(0, o.y() + c1.y(), c1.z()), at(0, o.y() + c2.y(), c2.z())}, pal.metal);
    b.contact(joints[0], post);
    const io::Mesh arm = make_tapered_cylinder(ra, ra, la, 1.0, segments(rng, 8, 16, 4));
    const auto arms =
        b.add_copies("arm", kBodyPath, arm,
                     {at(0, o.y(), 0) * rot(Vec3::UnitX(), a0) * at(0, rj, 0),
                      at(0, o.y() + c1.y(), c1.z()) * rot(Vec3::UnitX(), a1) * at(0, rj, 0)},
                     pal.metal);
    b.contact(arms[0], joints[0]);
    b.contact(arms[0], joints[1]);
    b.contact(arms[1], joints[1]);
    b.contact(arms[1], joints[2]);
    const int sock = add_down_head(b, pal, head, Vec3(0, o.y() + c2.y() - rj, c2.z()));
    b.contact(sock, joints[2]);
}

/// Canopy, then a chain of links or a cord, head hanging from its end.
void add_hanging_lamp(ShapeBuilder& b, const Palette& pal, Rng& rng, const DownHead& head) {
    const bool chain = rng.chance(0.6);
    b.feature("suspension", chain ? "chain" : "cord");
    const double rcan = rng.uniform(0.04, 0.07), hcan = rng.uniform(0.02, 0.04);
    const double drop = rng.uniform(0.3, 0.9);
    const double y_can = 0.0;  // canopy bottom; the floor shift moves everything up
    const int canopy = b.add(
        "canopy", kBodyPath,
        make_tapered_cylinder(rcan, rcan, hcan, rng.uniform(0.6, 1.0), segments(rng, 16, 32, 4)),
        at(0, y_can, 0), pal.metal);
    double y_end = 0.0;
    if (chain) {
        const int n = rng.integer(3, 7);
        const double R = rng.uniform(0.012, 0.02), rt = rng.uniform(0.15, 0.25) * R;
        const io::Mesh link =
            transformed(make_torus(R, rt, segments(rng, 12, 24, 4), 4 * rng.integer(2, 3)),
                        rot(Vec3::UnitX(), 0.5 * kPi));
        std::vector<Affine> where;
        const double yc0 = y_can - R - rt;
        for (int k = 0; k < n; ++k) {
            const double y = yc0 - k * (2 * R - 2 * rt);
            where.push_back(k % 2 ? at_rot_y(0, y, 0, 0.5 * kPi) : at(0, y, 0));
        }
        const auto links = b.add_copies("chain_link", kBodyPath, link, where, pal.metal);
        b.contact(links[0], canopy);
        for (int k = 1; k < n; ++k)
            b.contact(links[static_cast<std::size_t>(k - 1)], links[static_cast<std::size_t>(k)]);
        y_end = yc0 - (n - 1) * (2 * R - 2 * rt) - R - rt;
        const int sock = add_down_head(b, pal, head, Vec3(0, y_end, 0));
        b.contact(sock, links.back());
    } else {
        const double rc = rng.uniform(0.003, 0.005);
        const int cord = b.add("cord", kBodyPath,
                               make_tapered_cylinder(rc, rc, drop, 1.0, segments(rng, 8, 12, 4)),
                               at(0, y_can - drop, 0), pal.metal);
        b.contact(cord, canopy);
        const int sock = add_down_head(b, pal, head, Vec3(0, y_can - drop, 0));
        b.contact(sock, cord);
    }
}

}  // namespace

SynthShape generate_lamp(Rng& rng, int index) {
    ShapeBuilder b("lamp");
    const Palette pal = make_palette(b, rng);
    const int kind = pick_feature(b, rng, "type", {0.35, 0.35, 0.3}, {"floor", "desk", "hanging"});
    const LampHead head = make_lamp_head(b, rng, kind);
    if (kind == 0) {
        add_floor_lamp(b, pal, rng, head);
    } else {
        const DownHead down(head);
        if (kind == 1)
            add_desk_lamp(b, pal, rng, down);
        else
            add_hanging_lamp(b, pal, rng, down);
    }
    return b.finish(Category::lamp, index);
}

}  // namespace partasm::pipeline::synth
