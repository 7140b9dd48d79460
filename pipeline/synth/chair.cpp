// Chairs: four legs (with none / H / box / ring stretchers), swivel (column, hub, star legs,
// wheels), sled and cantilever tube frames; solid, slatted, ladder and spindle backs; arms;
// seat cushions; since generator 1.3 stools (no back) and three sizes: dining/office (seat
// height 0.42-0.48 m, seat 0.40-0.55 m wide), lounge (0.36-0.42 m high, 0.55-0.72 m wide) and
// bar (0.62-0.78 m high).
//
// Contact rule used throughout: parts meet on shared planes, or a flat face touches a polygon
// vertex line of a round part (tessellations are multiples of 4 or 8 with a vertex at angle 0,
// see primitives.h), so that touching parts are at distance 0 and do not overlap.
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A bar along X centred at the origin: box (size L x t x t) or cylinder of diameter t.
io::Mesh bar_x(double length, double t, bool round, int segs) {
    if (!round) return make_box(Vec3(length, t, t));
    const io::Mesh m = make_tapered_cylinder(0.5 * t, 0.5 * t, length, 1.0, segs);
    return transformed(m, rot(Vec3::UnitZ(), -0.5 * kPi) * at(0.0, -0.5 * length, 0.0));
}

/// Keeps d at least 20% away from w (so that parts of one label built from them are not
/// geometrically equivalent unless they are exact copies).
double separate(double d, double w, Rng& rng) {
    if (std::abs(d - w) >= 0.2 * 0.5 * (d + w)) return d;
    return rng.chance(0.5) ? w * 0.78 : w * 1.24;
}

const std::string kBasePath = "chair/chair_base", kSeatPath = "chair/chair_seat",
                  kBackPath = "chair/chair_back", kArmPath = "chair/chair_arm";

/// The chair's base kind, seat and leg dimensions, drawn before any part is placed.
struct ChairPlan {
    int base_kind = 0;   // four_leg swivel sled cantilever
    int size = 0;        // dining lounge bar
    bool stool = false;  // no back
    bool four_leg = false, swivel = false;
    int stretcher = 0;  // none h box ring
    int leg_style = 0;  // square tapered_square round tapered_round
    bool round = false;
    double W = 0, D = 0, H = 0, ts = 0, yb = 0, seat_corner = 0, seat_bevel = 0, lt = 0, inset = 0;
    double leg_x = 0, leg_z = 0;
    int round_segs = 0;
};

ChairPlan plan_chair(ShapeBuilder& b, Rng& rng) {
    ChairPlan c;
    c.base_kind = pick_feature(b, rng, "base", {0.55, 0.2, 0.12, 0.13},
                               {"four_leg", "swivel", "sled", "cantilever"});
    c.four_leg = c.base_kind == 0, c.swivel = c.base_kind == 1;

    if (c.four_leg) c.stretcher = rng.weighted({0.35, 0.25, 0.25, 0.15});
    c.leg_style = rng.integer(0, 3);
    if (c.stretcher == 3 && c.leg_style < 2) c.leg_style += 2;
    c.round = c.leg_style >= 2;

    c.size = pick_feature(b, rng, "size", {0.7, 0.18, 0.12}, {"dining", "lounge", "bar"});
    double& W = c.W;
    double& D = c.D;
    W = rng.uniform(0.40, 0.55), D = rng.uniform(0.38, 0.52);
    if (c.swivel) W = rng.uniform(0.46, 0.56), D = rng.uniform(0.44, 0.52);
    if (c.size == 1) W = rng.uniform(0.55, 0.72), D = rng.uniform(0.5, 0.68);
    // Stools: four legs under a small seat and no back (half the bar chairs, a tenth of the
    // dining ones; lounge seats without a back would be low tables).
    c.stool = c.four_leg && c.size != 1 && rng.chance(c.size == 2 ? 0.5 : 0.1);
    if (c.stool) W = rng.uniform(0.3, 0.42), D = rng.uniform(0.3, 0.42);
    if (c.stretcher == 2 || c.stretcher == 3) D = W;  // box / ring: square footprint, 4 copies
    if (c.stretcher == 1) D = std::min(separate(D, W, rng), 0.62);
    c.H = c.size == 1   ? rng.uniform(0.36, 0.42)
          : c.size == 2 ? rng.uniform(0.62, 0.78)
                        : rng.uniform(0.42, 0.48);
    c.ts = rng.uniform(0.02, c.swivel ? 0.08 : 0.06);
    c.yb = c.H - c.ts;
    c.seat_corner = rng.chance(0.6) ? rng.uniform(0.005, 0.04) : 0.0;
    c.seat_bevel = rng.chance(0.6) ? rng.uniform(0.002, std::min(0.01, c.ts / 3)) : 0.0;
    c.lt = rng.uniform(0.028, 0.05);
    const double lt = c.lt;
    double& inset = c.inset;
    inset = std::max(rng.uniform(0.0, 0.03), c.seat_corner + 0.002) + c.seat_bevel;
    // A foot ring around legs near the seat's corners would be as wide as the seat.
    if (c.stretcher == 3) inset = std::max(inset, 0.2 * W - 0.85 * lt + rng.uniform(0.01, 0.03));
    if (c.four_leg && c.stretcher != 0) {
        // Stretchers as long as the legs would pass for legs: move the footprint.
        const double span = W - 2 * inset - 2 * lt;
        const double moved = keep_apart(span, c.yb, 0.16, rng);
        W += moved - span;
        if (c.stretcher != 1)
            D = W;
        else
            D = keep_apart(D, W, 0.2, rng);
        const double zspan = D - 2 * inset - 2 * lt;
        if (c.stretcher == 1) D += keep_apart(zspan, c.yb, 0.16, rng) - zspan;
    }
    c.leg_x = 0.5 * W - inset - 0.5 * lt, c.leg_z = 0.5 * D - inset - 0.5 * lt;
    c.round_segs = segments(rng, 8, 32, 8);
    return c;
}

/// The H stretcher: two side bars between front and back legs, one middle bar between them.
void add_h_stretcher(ShapeBuilder& b, const Palette& pal, const ChairPlan& c,
                     const std::vector<int>& legs, double hs, double hw, double st, int bar_segs) {
    b.feature("stretcher", "h");
    const double lz = 2.0 * (c.leg_z - hw);
    const auto sides = b.add_copies(
        "stretcher", kBasePath, bar_x(lz, st, c.round, bar_segs),
        {at_rot_y(c.leg_x, hs, 0, 0.5 * kPi), at_rot_y(-c.leg_x, hs, 0, 0.5 * kPi)}, pal.wood);
    b.contact(sides[0], legs[0]);
    b.contact(sides[0], legs[3]);
    b.contact(sides[1], legs[1]);
    b.contact(sides[1], legs[2]);
    const double lm = 2.0 * (c.leg_x - 0.5 * st);
    const int mid = b.add("stretcher", kBasePath, bar_x(lm, 0.8 * st, c.round, bar_segs),
                          at(0, hs, 0), pal.wood);
    b.contact(mid, sides[0]);
    b.contact(mid, sides[1]);
}

void add_four_leg_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c,
                       int seat) {
    const double lt = c.lt, yb = c.yb, leg_x = c.leg_x, leg_z = c.leg_z;
    static const char* styles[] = {"square", "tapered_square", "round", "tapered_round"};
    b.feature("leg", styles[c.leg_style]);
    const double bottom_ratio =
        (c.leg_style == 1 || c.leg_style == 3) ? rng.uniform(0.55, 0.8) : 1.0;
    auto half_width = [&](double y) {
        return 0.5 * lt * (bottom_ratio + (1.0 - bottom_ratio) * y / yb);
    };
    io::Mesh leg = c.round ? make_tapered_cylinder(0.5 * lt * bottom_ratio, 0.5 * lt * bottom_ratio,
                                                   yb, 1.0 / bottom_ratio, c.round_segs)
                           : make_tapered_square(lt * bottom_ratio, lt, yb);
    const auto legs = b.add_copies(
        "leg", kBasePath, leg,
        {at(leg_x, 0, leg_z), at(-leg_x, 0, leg_z), at(-leg_x, 0, -leg_z), at(leg_x, 0, -leg_z)},
        pal.wood);
    b.contact(legs, seat);
    const double hs = rng.uniform(0.12, 0.24);
    const double hw = half_width(hs);
    // Thinner than the leg where it meets it, so that crossing stretchers do not overlap.
    const double st = std::min(rng.uniform(0.45, 0.7) * lt, 1.8 * hw);
    const int bar_segs = segments(rng, 8, 24, 4);
    if (c.stretcher == 1) {
        add_h_stretcher(b, pal, c, legs, hs, hw, st, bar_segs);
    } else if (c.stretcher == 2) {
        b.feature("stretcher", "box");
        const double l = 2.0 * (leg_x - hw);
        add_leg_frame(b, "stretcher", kBasePath, bar_x(l, st, c.round, bar_segs),
                      Vec3(leg_x, hs, leg_z), legs, pal.wood);
    } else if (c.stretcher == 3) {
        b.feature("stretcher", "ring");
        const double rt = 0.5 * st;
        const double major = std::sqrt(2.0) * leg_x - hw - rt;
        const int ring =
            b.add("foot_ring", kBasePath,
                  make_torus(major, rt, segments(rng, 24, 48, 8), segments(rng, 8, 12, 4)),
                  at(0, hs, 0), pal.metal);
        b.contact(legs, ring);
    }
}

/// Gas lift on a star hub with n legs, a wheel under each.
void add_swivel_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c, int seat) {
    const double yb = c.yb;
    const int n = rng.integer(4, 5);
    const double rw = rng.uniform(0.022, 0.032), ww = rng.uniform(0.018, 0.026);
    const double rh = rng.uniform(0.035, 0.055), hh = rng.uniform(0.04, 0.07);
    const double reach = rng.uniform(0.26, 0.33);
    const double lh = rng.uniform(0.025, 0.04), lw = rng.uniform(0.035, 0.05);
    const double yh = 2.0 * rw;
    const double rc = rng.uniform(0.6, 0.85) * rh;
    const int hub =
        b.add("star_hub", kBasePath, make_tapered_cylinder(rh, rh, hh, 1.0, n * rng.integer(3, 6)),
              at(0, yh, 0), pal.metal);
    const int col =
        b.add("gas_lift", kBasePath,
              make_tapered_cylinder(rc, rc, yb - yh - hh, 1.0, segments(rng, 12, 32, 4)),
              at(0, yh + hh, 0), pal.metal);
    b.contact(col, hub);
    b.contact(col, seat);
    const double len = reach - rh;
    const io::Mesh leg_mesh = make_rounded_box(Vec3(len, lh, lw), std::min(0.4 * rw, 0.3 * lw),
                                               rng.uniform(0.0, 0.3) * lh, 2, 1);
    const io::Mesh wheel_mesh =
        transformed(make_tapered_cylinder(rw, rw, ww, 1.0, segments(rng, 12, 24, 4)),
                    rot(Vec3::UnitX(), 0.5 * kPi) * at(0, -0.5 * ww, 0));
    std::vector<Affine> leg_at, wheel_at;
    for (int k = 0; k < n; ++k) {
        const double a = 0.5 * kPi + 2.0 * kPi * k / n;  // one leg forward: mirror-symmetric
        leg_at.push_back(at_rot_y(0, 0, 0, a) * at(rh + 0.5 * len, yh + 0.5 * lh, 0));
        wheel_at.push_back(at_rot_y(0, 0, 0, a) * at(reach - rw - 0.006, rw, 0));
    }
    const auto legs = b.add_copies("star_leg", kBasePath, leg_mesh, leg_at, pal.metal);
    const auto wheels = b.add_copies("wheel", kBasePath, wheel_mesh, wheel_at, pal.metal);
    for (int k = 0; k < n; ++k) {
        b.contact(legs[static_cast<std::size_t>(k)], hub);
        b.contact(wheels[static_cast<std::size_t>(k)], legs[static_cast<std::size_t>(k)]);
    }
}

/// Sled or cantilever: two tube frames, one per side, exact copies, and an optional crossbar.
void add_tube_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c, int seat) {
    const double yb = c.yb;
    const double r = rng.uniform(0.009, 0.014);
    const double fx = 0.5 * c.W - c.inset - r;
    const double zf = 0.5 * c.D - c.inset - r;
    const int tube_segs = segments(rng, 8, 20, 4);
    const double bend = rng.uniform(0.03, 0.07);
    std::vector<Vec3> path;
    double cross_y = 0.0, cross_z = 0.0;
    if (c.base_kind == 2) {
        path = {{0, yb, zf}, {0, r, zf}, {0, r, -zf}, {0, yb, -zf}};
        cross_y = rng.uniform(r + bend + 0.04, yb - 0.06);
        cross_z = zf;
    } else {
        const double zb = -zf - rng.uniform(0.0, 0.06);
        path = {{0, r, zb}, {0, r, zf}, {0, yb - r, zf}, {0, yb - r, -zf}};
        cross_y = r;
        cross_z = zb + 0.03;
    }
    const io::Mesh tube =
        make_swept_tube(round_corners(path, bend, rng.integer(4, 8)), Vec3::UnitX(), r, tube_segs);
    const auto frames = b.add_copies(c.base_kind == 2 ? "sled_frame" : "cantilever_frame",
                                     kBasePath, tube, {at(fx, 0, 0), at(-fx, 0, 0)}, pal.metal);
    b.contact(frames, seat);
    if (rng.chance(0.6)) {
        b.feature("stretcher", "crossbar");
        const int bar =
            b.add("stretcher", kBasePath,
                  bar_x(2.0 * (fx - r), rng.uniform(0.6, 0.9) * 2.0 * r, true, tube_segs),
                  at(0, cross_y, cross_z), pal.metal);
        b.contact(frames, bar);
    }
}

/// The back's parts and the planes the arms and the cushion meet: a solid panel (reclined by
/// `recline` about its bottom front edge at z = zp, thickness tb) or two posts.
struct ChairBack {
    std::vector<int> posts;
    int panel = -1;
    double zp = 0.0, tb = 0.0, recline = 0.0, front_z = 0.0;
};

ChairBack add_solid_back(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c,
                         int seat, double hb, bool cushion, bool arms) {
    ChairBack back;
    back.tb = rng.uniform(0.015, 0.04);
    back.recline =
        cushion ? 0.0 : rng.uniform(0.0, 0.2);  // cushions sit flush against upright panels
    back.zp = -0.5 * c.D + c.inset;
    const double tb = back.tb, recline = back.recline, zp = back.zp;
    const double wp = 2.0 * c.leg_x + c.lt;
    const double rcp =
        rng.chance(0.5) ? rng.uniform(0.3, 1.0) * std::min(0.5 * c.lt, 0.45 * wp) : 0.0;
    io::Mesh m = transformed(make_rounded_box(Vec3(wp, tb, hb), rcp, 0.0, rng.integer(2, 5), 0),
                             rot(Vec3::UnitX(), 0.5 * kPi));
    Affine place = at(0, c.H, zp) * rot(Vec3::UnitX(), -recline) * at(0, 0.5 * hb, 0.5 * tb);
    // Generator 1.7: half the panels of chairs without arms or a cushion (which meet the panel's
    // front plane) are bent plywood, bowed backwards by 6-14 % of their width; the bow's apex
    // stands where the flat panel's back would, its ends come forward on the seat (the draw is
    // made for those chairs only, after the panel's others).
    if (!arms && !cushion && rng.chance(0.5)) {
        b.feature("back_shape", "curved");
        m = make_bent_board(wp, hb, tb, wp * rng.uniform(0.06, 0.14), 2 * rng.integer(4, 10));
        place = at(0, c.H, zp) * rot(Vec3::UnitX(), -recline);
    } else {
        b.feature("back_shape", "flat");
    }
    back.panel = b.add("back_panel", kBackPath, m, place, c.swivel ? pal.fabric : pal.wood);
    b.contact(back.panel, seat);
    back.front_z = zp + tb;
    return back;
}

/// Ladder back: n rails between the posts, at least 2 cm apart.
void add_back_rails(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c,
                    const std::vector<int>& posts, double hb, int budget, double span, double rd,
                    double rh, double rail_top) {
    const double H = c.H;
    int n = std::clamp(rng.integer(2, 5), 2, std::max(2, budget - 2));
    const double y0 = H + std::max(0.14, 0.35 * hb), y1 = rail_top - 0.5 * rh;
    // Rails at least 2 cm apart.
    while (n > 2 && (y1 - y0) / (n - 1) < rh + 0.02) --n;
    const double rail_h = std::min(rh, y1 - y0 - 0.02);
    std::vector<Affine> rails;
    for (int k = 0; k < n; ++k) rails.push_back(at(0, y1 - (y1 - y0) * k / (n - 1), -c.leg_z));
    const auto r =
        b.add_copies("back_rail", kBackPath, make_box(Vec3(span, rail_h, rd)), rails, pal.wood);
    for (int id : r) b.contact(posts, id);
}

/// Slat or spindle back: a top rail on the posts, upright slats or spindles from the seat to it.
void add_back_uprights(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c, int seat,
                       const std::vector<int>& posts, int back_kind, int budget, double span,
                       double rd, double rh, double rail_top) {
    const double H = c.H;
    const int rail = b.add("back_top_rail", kBackPath, make_box(Vec3(span, rh, rd)),
                           at(0, rail_top - 0.5 * rh, -c.leg_z), pal.wood);
    b.contact(posts, rail);
    const double vh = rail_top - rh - H;
    const bool spindle = back_kind == 3;
    const double w = spindle ? 2.0 * rng.uniform(0.006, 0.012) : rng.uniform(0.03, 0.08);
    int n = spindle ? rng.integer(3, 7) : rng.integer(1, 5);
    n = std::min(n, std::max(1, budget - 3));
    while (n > 1 && (span - n * w) / (n + 1) < 0.02) --n;
    const double gap = (span - n * w) / (n + 1);
    const io::Mesh m =
        spindle ? make_tapered_cylinder(0.5 * w, 0.5 * w, vh, 1.0, segments(rng, 8, 16, 4))
                : make_box(Vec3(w, vh, std::min(rd, rng.uniform(0.012, 0.025))));
    std::vector<Affine> where;
    for (int k = 0; k < n; ++k) {
        const double x = -0.5 * span + gap + 0.5 * w + k * (w + gap);
        where.push_back(at(x, spindle ? H : H + 0.5 * vh, -c.leg_z));
    }
    const auto v =
        b.add_copies(spindle ? "back_spindle" : "back_slat", kBackPath, m, where, pal.wood);
    for (int id : v) {
        b.contact(id, seat);
        b.contact(id, rail);
    }
}

/// Two back posts on the seat's back legs, with rails (ladder), slats or spindles between them.
ChairBack add_post_back(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c, int seat,
                        int back_kind, double hb, int budget) {
    ChairBack back;
    const double H = c.H, lt = c.lt, leg_x = c.leg_x, leg_z = c.leg_z;
    const int post_segs = segments(rng, 8, 24, 4);
    const io::Mesh post = c.round ? make_tapered_cylinder(0.5 * lt, 0.5 * lt, hb, 1.0, post_segs)
                                  : make_box(Vec3(lt, hb, lt));
    const double py = c.round ? H : H + 0.5 * hb;
    back.posts = b.add_copies("back_post", kBackPath, post,
                              {at(leg_x, py, -leg_z), at(-leg_x, py, -leg_z)}, pal.wood);
    b.contact(back.posts, seat);
    back.front_z = -leg_z + 0.5 * lt;
    const double span = 2.0 * (leg_x - 0.5 * lt);
    const double rd = rng.uniform(0.5, 0.9) * lt;
    const double rh = rng.uniform(0.035, 0.08);
    const double rail_top = H + hb - rng.uniform(0.0, 0.03);
    if (back_kind == 2)
        add_back_rails(b, pal, rng, c, back.posts, hb, budget, span, rd, rh, rail_top);
    else
        add_back_uprights(b, pal, rng, c, seat, back.posts, back_kind, budget, span, rd, rh,
                          rail_top);
    return back;
}

/// The arms' supports on the seat (empty without arms) and their size.
struct ChairArms {
    std::vector<int> supports;
    double support_w = 0.0, support_depth = 0.0;
};

/// Two arm supports on the seat, an arm rest on each reaching back to the posts or the panel.
ChairArms add_arms(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c, int seat,
                   const ChairBack& back, int back_kind, double ha) {
    ChairArms arms;
    const double H = c.H, D = c.D, inset = c.inset, leg_x = c.leg_x;
    b.feature("arms", "arms");
    arms.support_w = rng.uniform(0.7, 1.0) * c.lt;
    const double sd = rng.uniform(0.025, 0.05);
    arms.support_depth = sd;
    const double zs = 0.5 * D - inset - 0.5 * sd;
    const auto supports =
        b.add_copies("arm_support", kArmPath, make_box(Vec3(arms.support_w, ha, sd)),
                     {at(leg_x, H + 0.5 * ha, zs), at(-leg_x, H + 0.5 * ha, zs)}, pal.wood);
    b.contact(supports, seat);
    arms.supports = supports;
    const double aw = arms.support_w + rng.uniform(0.0, 0.03), at_ = rng.uniform(0.02, 0.035);
    const double ya = H + ha;
    double zback = back.front_z;
    if (back_kind == 0) {
        const double s = (ya - H - back.tb * std::sin(back.recline)) / std::cos(back.recline);
        zback = back.zp - s * std::sin(back.recline) + back.tb * std::cos(back.recline);
    }
    const double zfront = 0.5 * D - inset + rng.uniform(0.0, 0.03);
    const double len = zfront - zback, zmid = 0.5 * (zfront + zback);
    io::Mesh rest = make_box(Vec3(aw, at_, len));
    std::vector<Affine> places{at(leg_x, ya + 0.5 * at_, zmid), at(-leg_x, ya + 0.5 * at_, zmid)};
    // Generator 1.8: half the arm rests are bent outwards in plan (a rail with square ends,
    // make_bent_rail) by 6-12 % of their length. Their ends' mid-lines stay where the straight
    // rest's were, against the back's posts or panel; the bow is made shallower where the rest
    // would otherwise leave more than half the support's top uncovered.
    if (rng.chance(0.5)) {
        b.feature("arm_shape", "curved");
        double sag = len * rng.uniform(0.06, 0.12);
        const double u = std::abs(zs - zmid);
        const auto offset = [&](double sg) {  // the mid-line's outward offset above the support
            const double R = (0.25 * len * len + sg * sg) / (2.0 * sg);
            return std::sqrt(R * R - u * u) - (R - sg);
        };
        while (offset(sag) > 0.5 * arms.support_w) sag *= 0.8;
        rest = make_bent_rail(len, at_, aw, sag, 2 * rng.integer(3, 8));
        const double out = leg_x + 0.5 * aw + sag;  // the outer apex, where the rail's z = 0 is
        places = {at(out, ya, zmid) * rot(Vec3::UnitY(), -0.5 * kPi),
                  at(-out, ya, zmid) * rot(Vec3::UnitY(), 0.5 * kPi)};
    } else {
        b.feature("arm_shape", "flat");
    }
    const auto rests = b.add_copies("arm_rest", kArmPath, rest, places, pal.wood);
    for (int k = 0; k < 2; ++k) {
        b.contact(rests[static_cast<std::size_t>(k)], supports[static_cast<std::size_t>(k)]);
        b.contact(rests[static_cast<std::size_t>(k)],
                  back.posts.empty() ? back.panel : back.posts[static_cast<std::size_t>(k)]);
    }
    return arms;
}

/// A seat cushion between the back and the seat's front edge (and between the arms).
void add_cushion(ShapeBuilder& b, const Palette& pal, Rng& rng, const ChairPlan& c, int seat,
                 const ChairBack& back, bool has_arms, const ChairArms& arms) {
    const double H = c.H, D = c.D, inset = c.inset;
    const double tb = back.tb, recline = back.recline;
    b.feature("cushion", "cushion");
    const double xh = has_arms ? c.leg_x - 0.5 * arms.support_w : 0.5 * c.W - inset;
    const double ct = rng.uniform(0.03, 0.08), cb = rng.uniform(0.3, 0.45) * ct;
    double z0 = back.front_z;
    if (back.panel >= 0) {
        // Against the reclined panel's front face where the cushion's flat back begins
        // (its bottom bevel clears the panel below).
        const double yp = std::max(0.0, (cb - tb * std::sin(recline)) / std::cos(recline));
        z0 = back.zp - yp * std::sin(recline) + tb * std::cos(recline);
    }
    const double z1 = 0.5 * D - inset;
    double cr = rng.uniform(0.01, 0.04);
    // Rounded corners: the cushion's flat back touches the back posts only where they are
    // clear of the corner (contact_if_touching below decides).
    if (has_arms) cr = std::min(cr, 0.6 * arms.support_depth);
    const int cu = b.add(
        "seat_cushion", kSeatPath,
        make_rounded_box(Vec3(2.0 * xh, ct, z1 - z0), cr, cb, rng.integer(2, 4), rng.integer(2, 4)),
        at(0, H + 0.5 * ct, 0.5 * (z0 + z1)), pal.fabric);
    b.contact(cu, seat);
    b.contact_if_touching(back.posts, cu);
    if (back.panel >= 0) b.contact_if_touching(back.panel, cu);
    if (has_arms) b.contact(arms.supports, cu);
}

}  // namespace

SynthShape generate_chair(Rng& rng, int index) {
    ShapeBuilder b("chair");
    const Palette pal = make_palette(b, rng);
    const ChairPlan c = plan_chair(b, rng);
    const int seat = b.add("seat", kSeatPath,
                           make_rounded_box(Vec3(c.W, c.ts, c.D), c.seat_corner, c.seat_bevel,
                                            rng.integer(1, 4), rng.integer(1, 3)),
                           at(0.0, c.yb + 0.5 * c.ts, 0.0), pal.wood);

    if (c.four_leg)
        add_four_leg_base(b, pal, rng, c, seat);
    else if (c.swivel)
        add_swivel_base(b, pal, rng, c, seat);
    else
        add_tube_base(b, pal, rng, c, seat);

    // Stools have no back, so nothing an arm rest or a back cushion would meet.
    const bool arms = !c.stool && rng.chance(0.35);
    const bool cushion = !c.stool && rng.chance(0.3);
    const int back_kind = c.stool ? 4
                          : c.swivel
                              ? 0
                              : rng.weighted({0.3, 0.25, 0.25, 0.2});  // solid slat ladder spindle
    static const char* back_names[] = {"solid", "slat", "ladder", "spindle", "none"};
    b.feature("back", back_names[back_kind]);
    if (c.stool) return b.finish(Category::chair, index);
    double hb = c.swivel ? rng.uniform(0.42, 0.6) : rng.uniform(0.35, 0.55);
    // Back posts (height hb) are taller than the legs; a solid back panel is clearly taller or
    // lower than the seat is deep, or it would pass for a second seat.
    if (back_kind != 0)
        hb = std::max(hb, c.yb * rng.uniform(1.22, 1.45));
    else
        hb = keep_apart(hb, c.D, 0.3, rng, c.swivel ? 1 : 0);
    const double ha = rng.uniform(0.18, 0.25);
    // Parts still to come, so that the total stays <= 20.
    const int budget = 20 - b.part_count() - (arms ? 4 : 0) - (cushion ? 1 : 0);
    const ChairBack back = back_kind == 0
                               ? add_solid_back(b, pal, rng, c, seat, hb, cushion, arms)
                               : add_post_back(b, pal, rng, c, seat, back_kind, hb, budget);

    const ChairArms arm_parts =
        arms ? add_arms(b, pal, rng, c, seat, back, back_kind, ha) : ChairArms{};
    if (cushion) add_cushion(b, pal, rng, c, seat, back, arms, arm_parts);
    return b.finish(Category::chair, index);
}

}  // namespace partasm::pipeline::synth
