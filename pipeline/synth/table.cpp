// Tables: four legs (aprons, lower shelf, drawers), trestle (feet, uprights, cleats, stretcher)
// and pedestal (column on a disc or on radiating feet); rectangular or round tops. Dining
// heights 0.70-0.77 m, coffee tables 0.38-0.50 m.
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

io::Mesh round_top(double r, double t, double bevel, int segs) {
    if (bevel <= 0.0) return make_tapered_cylinder(r, r, t, 1.0, segs);
    return make_lathe_solid(
        {{0, 0}, {r - bevel, 0}, {r, bevel}, {r, t - bevel}, {r - bevel, t}, {0, t}}, segs);
}

const std::string kTopPath = "table/tabletop", kBasePath = "table/table_base",
                  kDrawerPath = "table/table_base/drawer";

/// The table's kind and top, drawn first: every base is sized to the top.
struct TableTop {
    int kind = 0;  // four_leg trestle pedestal
    bool round = false, coffee = false;
    double H = 0, tt = 0, yt = 0, W = 0, D = 0, R = 0, bevel = 0, corner = 0;
    int part = -1;
};

TableTop add_table_top(ShapeBuilder& b, const Palette& pal, Rng& rng) {
    TableTop t;
    const int kind = t.kind =
        pick_feature(b, rng, "base", {0.5, 0.2, 0.3}, {"four_leg", "trestle", "pedestal"});
    const bool round = t.round = kind == 0 ? rng.chance(0.2) : kind == 2 ? rng.chance(0.7) : false;
    b.feature("top", round ? "round" : "rect");

    const bool coffee = t.coffee = kind == 0 && rng.chance(0.2);
    const double H = t.H = coffee ? rng.uniform(0.38, 0.5) : rng.uniform(0.70, 0.77);
    const double tt = t.tt = rng.uniform(0.02, 0.05);
    const double yt = t.yt = H - tt;
    double& W = t.W;
    double& D = t.D;
    // Since generator 1.3 as long and as narrow as real dining tables and desks get.
    W = coffee ? rng.uniform(0.7, 1.3) : rng.uniform(0.8, 2.2);
    D = coffee ? rng.uniform(0.45, 0.75) : rng.uniform(0.45, 1.0);
    if (kind == 2 && !round) W = rng.uniform(0.6, 1.0), D = rng.uniform(0.6, 1.0);
    if (std::abs(W - D) < 0.2 * 0.5 * (W + D)) D = (kind == 2 && !round) ? W : 0.75 * W;
    const double R = t.R = round ? rng.uniform(0.3, kind == 2 ? 0.6 : 0.55) : 0.0;
    const double bevel = t.bevel =
        rng.chance(0.5) ? rng.uniform(0.002, std::min(0.01, tt / 3)) : 0.0;
    const double corner = t.corner =
        round ? 0.0 : (rng.chance(0.6) ? rng.uniform(0.005, kind == 1 ? 0.04 : 0.1) : 0.0);
    const io::Mesh top_mesh = round ? round_top(R, tt, bevel, segments(rng, 24, 64, 8))
                                    : make_rounded_box(Vec3(W, tt, D), corner, bevel,
                                                       rng.integer(2, 6), rng.integer(1, 3));
    t.part = b.add("tabletop", kTopPath, top_mesh, round ? at(0, yt, 0) : at(0, yt + 0.5 * tt, 0),
                   pal.wood);
    return t;
}

/// Four legs under the top at (lx, lz), (-lx, lz), (-lx, -lz), (lx, -lz).
struct TableLegs {
    std::vector<int> ids;
    bool round = false;
    double lt = 0, br = 0, lx = 0, lz = 0, yt = 0;
    /// Half the leg's width at height y (tapered legs grow upward to lt / 2 under the top).
    double half_width(double y) const { return 0.5 * lt * (br + (1.0 - br) * y / yt); }
};

TableLegs add_table_legs(ShapeBuilder& b, const Palette& pal, Rng& rng, const TableTop& t) {
    TableLegs l;
    const double yt = l.yt = t.yt;
    const int style = rng.integer(0, 3);  // square tapered_square round tapered_round
    const bool round_leg = l.round = style >= 2;
    const double lt = l.lt = t.coffee ? rng.uniform(0.035, 0.06) : rng.uniform(0.04, 0.08);
    const double br = l.br = (style == 1 || style == 3) ? rng.uniform(0.55, 0.8) : 1.0;
    double& lx = l.lx;
    double& lz = l.lz;
    if (t.round) {
        lx = lz = (t.R - t.bevel - 0.6 * lt - rng.uniform(0.0, 0.08)) / std::sqrt(2.0);
    } else {
        const double inset = std::max(rng.uniform(0.0, 0.06), t.corner) + t.bevel + 0.002;
        lx = 0.5 * t.W - inset - 0.5 * lt;
        lz = 0.5 * t.D - inset - 0.5 * lt;
    }
    const io::Mesh leg = round_leg ? make_tapered_cylinder(0.5 * lt * br, 0.5 * lt * br, yt,
                                                           1.0 / br, segments(rng, 8, 32, 8))
                                   : make_tapered_square(lt * br, lt, yt);
    l.ids =
        b.add_copies("leg", kBasePath, leg,
                     {at(lx, 0, lz), at(-lx, 0, lz), at(-lx, 0, -lz), at(lx, 0, -lz)}, pal.wood);
    b.contact(l.ids, t.part);
    return l;
}

/// The aprons under the top: x-aprons of length lenx at height ya (centre), thickness at_.
struct Aprons {
    double ah = 0, at_ = 0, ya = 0, lenx = 0;
};

/// Drawers in the front apron's place: one between two short aprons, or two side by side.
void add_table_drawers(ShapeBuilder& b, const Palette& pal, Rng& rng, const TableTop& t,
                       const TableLegs& l, const Aprons& a, int drawers) {
    const double yt = t.yt, lz = l.lz, lenx = a.lenx, ah = a.ah, at_ = a.at_, ya = a.ya;
    const std::vector<int>& legs = l.ids;
    const int top = t.part;
    b.feature("drawers", drawers == 1 ? "one" : "two");
    // One drawer sits in the middle of the front between two short aprons (a front
    // as long as the back apron would pass for a copy of it); two fill the front.
    const double fw = drawers == 1 ? lenx * rng.uniform(0.4, 0.6) : 0.5 * lenx;
    const double dd = std::min(rng.uniform(0.3, 0.5), 2.0 * lz - at_ - 0.06);
    const io::Mesh front = make_box(Vec3(fw, ah, at_));
    const io::Mesh box = make_box(Vec3(fw - 0.02, ah - 0.01, dd));
    bool knob = false;
    const io::Mesh handle = make_handle(rng, &knob);
    std::vector<Affine> fa, ba, ha;
    for (int k = 0; k < drawers; ++k) {
        const double x = drawers == 1 ? 0.0 : -0.5 * lenx + fw * (k + 0.5);
        fa.push_back(at(x, ya, lz));
        ba.push_back(at(x, yt - 0.5 * (ah - 0.01), lz - 0.5 * at_ - 0.5 * dd));
        ha.push_back(at(x, ya, lz + 0.5 * at_));
    }
    const auto fr = b.add_copies("drawer_front", kDrawerPath, front, fa, pal.wood2);
    const auto bx = b.add_copies("drawer_box", kDrawerPath, box, ba, pal.wood);
    const auto hd = b.add_copies("handle", kDrawerPath, handle, ha, pal.metal);
    for (int k = 0; k < drawers; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        if (drawers == 2) b.contact(fr[ku], legs[static_cast<std::size_t>(k == 0 ? 1 : 0)]);
        b.contact(fr[ku], top);
        b.contact(bx[ku], fr[ku]);
        b.contact(bx[ku], top);
        b.contact(hd[ku], fr[ku]);
    }
    if (drawers == 2) b.contact(fr[0], fr[1]);
    if (drawers == 1) {
        const double pw = 0.5 * (lenx - fw), px = 0.5 * fw + 0.5 * pw;
        const auto pieces = b.add_copies("apron", kBasePath, make_box(Vec3(pw, ah, at_)),
                                         {at(px, ya, lz), at(-px, ya, lz)}, pal.wood);
        b.contact(pieces[0], legs[0]), b.contact(pieces[1], legs[1]);
        b.contact(pieces, fr[0]);
        b.contact(pieces, top);
    }
}

/// Aprons between the legs under the top, with drawers in the front of rectangular tables.
void add_aprons(ShapeBuilder& b, const Palette& pal, Rng& rng, const TableTop& t,
                const TableLegs& l) {
    const double yt = t.yt, lx = l.lx, lz = l.lz;
    const std::vector<int>& legs = l.ids;
    b.feature("apron", "apron");
    Aprons a;
    const double ah = a.ah = rng.uniform(0.06, t.coffee ? 0.09 : 0.12),
                 at_ = a.at_ = rng.uniform(0.018, 0.025);
    const double ya = a.ya = yt - 0.5 * ah;
    // Against the leg's widest section under the top (tapered legs grow upward).
    const double lenx = a.lenx = 2.0 * (lx - l.half_width(yt)),
                 lenz = 2.0 * (lz - l.half_width(yt));
    const int drawers = t.round ? 0 : rng.weighted({0.6, 0.25, 0.15});
    std::vector<int> aprons;
    if (std::abs(lenx - lenz) < 1e-9) {
        aprons = add_leg_frame(b, "apron", kBasePath, make_box(Vec3(lenx, ah, at_)),
                               Vec3(lx, ya, lz), legs, pal.wood);
    } else {
        std::vector<Affine> xs{at(0, ya, -lz)};
        if (drawers == 0) xs.insert(xs.begin(), at(0, ya, lz));
        const auto ax =
            b.add_copies("apron", kBasePath, make_box(Vec3(lenx, ah, at_)), xs, pal.wood);
        const auto az = b.add_copies(
            "apron", kBasePath, make_box(Vec3(lenz, ah, at_)),
            {at_rot_y(lx, ya, 0, 0.5 * kPi), at_rot_y(-lx, ya, 0, 0.5 * kPi)}, pal.wood);
        const int back = ax.back();
        b.contact(back, legs[2]), b.contact(back, legs[3]);
        if (drawers == 0) b.contact(ax[0], legs[0]), b.contact(ax[0], legs[1]);
        b.contact(az[0], legs[0]), b.contact(az[0], legs[3]);
        b.contact(az[1], legs[1]), b.contact(az[1], legs[2]);
        aprons = ax;
        aprons.insert(aprons.end(), az.begin(), az.end());
    }
    for (int id : aprons) b.contact(id, t.part);
    if (drawers > 0) add_table_drawers(b, pal, rng, t, l, a, drawers);
}

void add_four_leg_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const TableTop& t) {
    const TableLegs l = add_table_legs(b, pal, rng, t);
    const bool apron = rng.chance(0.6);
    if (apron) add_aprons(b, pal, rng, t, l);
    if (rng.chance(0.3)) {
        b.feature("shelf", "shelf");
        const double ys = rng.uniform(0.1, 0.3) * t.yt, th = rng.uniform(0.015, 0.025);
        const double h = l.half_width(ys + 0.5 * th);
        const double sx = l.round ? l.lx - h / std::sqrt(2.0) : l.lx - h;
        const double sz = l.round ? l.lz - h / std::sqrt(2.0) : l.lz - h;
        const int shelf = b.add("shelf", kBasePath, make_box(Vec3(2 * sx, th, 2 * sz)),
                                at(0, ys + 0.5 * th, 0), pal.wood);
        b.contact(l.ids, shelf);
    }
}

/// Two trestles (foot, upright, cleat under the top) joined by a stretcher.
void add_trestle_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const TableTop& t) {
    const double yt = t.yt, D = t.D;
    const int top = t.part;
    const double xe = 0.5 * t.W - rng.uniform(0.1, 0.25);
    // Feet clearly longer than the cleats under the top, so they do not pass for copies.
    const double hf = rng.uniform(0.04, 0.07), wf = rng.uniform(0.06, 0.1),
                 lf = rng.uniform(0.8, 0.95) * D;
    const double hc = rng.uniform(0.03, 0.06), lc = rng.uniform(0.5, 0.7) * lf;
    const double wu = std::min(rng.uniform(0.04, 0.08), wf), du = rng.uniform(0.08, 0.3);
    const double hu = yt - hc - hf;
    const auto feet =
        b.add_copies("trestle_foot", kBasePath,
                     make_rounded_box(Vec3(wf, hf, lf), rng.uniform(0.0, 0.03), 0.0, 3, 0),
                     {at(xe, 0.5 * hf, 0), at(-xe, 0.5 * hf, 0)}, pal.wood);
    const auto ups = b.add_copies("trestle_upright", kBasePath, make_box(Vec3(wu, hu, du)),
                                  {at(xe, hf + 0.5 * hu, 0), at(-xe, hf + 0.5 * hu, 0)}, pal.wood);
    const auto cleats =
        b.add_copies("trestle_cleat", kBasePath, make_box(Vec3(wf, hc, lc)),
                     {at(xe, yt - 0.5 * hc, 0), at(-xe, yt - 0.5 * hc, 0)}, pal.wood);
    for (int k = 0; k < 2; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        b.contact(ups[ku], feet[ku]);
        b.contact(ups[ku], cleats[ku]);
        b.contact(cleats[ku], top);
    }
    const double sh = rng.uniform(0.04, 0.08), sd = std::min(rng.uniform(0.02, 0.04), du);
    const int s = b.add("stretcher", kBasePath, make_box(Vec3(2.0 * (xe - 0.5 * wu), sh, sd)),
                        at(0, rng.uniform(0.25, 0.5) * yt, 0), pal.wood);
    b.contact(ups, s);
}

/// A column (with an optional support disc under the top) on radiating feet or a base disc.
void add_pedestal_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const TableTop& t) {
    const double yt = t.yt;
    const int top = t.part;
    const bool support = rng.chance(0.4);
    const double hs = support ? rng.uniform(0.015, 0.03) : 0.0;
    const double rs = rng.uniform(0.1, 0.2);
    const bool feet = rng.chance(0.5);
    b.feature("pedestal_base", feet ? "feet" : "disc");
    const double rc = rng.uniform(0.03, 0.08);
    const int nf = rng.integer(3, 4);
    const double hd = feet ? 0.0 : rng.uniform(0.02, 0.06);
    const double taper = feet ? rng.uniform(0.6, 1.0) : rng.uniform(0.6, 1.4);
    const double col_h = yt - hs - hd;
    const int col =
        b.add("column", kBasePath,
              make_tapered_cylinder(rc, rc, col_h, taper,
                                    feet ? nf * rng.integer(3, 8) : segments(rng, 12, 40, 4)),
              at(0, hd, 0), pal.wood);
    if (support) {
        const int sp = b.add("top_support", kBasePath,
                             make_tapered_cylinder(rs, rs, hs, 1.0, segments(rng, 16, 40, 4)),
                             at(0, yt - hs, 0), pal.wood);
        b.contact(sp, col);
        b.contact(sp, top);
    } else {
        b.contact(col, top);
    }
    if (feet) {
        const double lf = rng.uniform(0.2, 0.35), hf = rng.uniform(0.03, 0.06),
                     wf = rng.uniform(0.04, 0.07);
        const io::Mesh foot =
            make_rounded_box(Vec3(lf, hf, wf), rng.uniform(0.0, 0.4) * wf, 0.0, 2, 0);
        std::vector<Affine> where;
        const double r0 = rc;
        for (int k = 0; k < nf; ++k)
            where.push_back(at_rot_y(0, 0, 0, 2.0 * kPi * k / nf) * at(r0 + 0.5 * lf, 0.5 * hf, 0));
        const auto f = b.add_copies("foot", kBasePath, foot, where, pal.wood);
        b.contact(f, col);
    } else {
        const double rd = rng.uniform(0.18, 0.32);
        const int disc =
            b.add("base_disc", kBasePath,
                  round_top(rd, hd, rng.uniform(0.0, 0.4) * hd, segments(rng, 16, 48, 4)),
                  at(0, 0, 0), pal.wood);
        b.contact(disc, col);
    }
}

}  // namespace

SynthShape generate_table(Rng& rng, int index) {
    ShapeBuilder b("table");
    const Palette pal = make_palette(b, rng);
    const TableTop t = add_table_top(b, pal, rng);
    if (t.kind == 0)
        add_four_leg_base(b, pal, rng, t);
    else if (t.kind == 1)
        add_trestle_base(b, pal, rng, t);
    else
        add_pedestal_base(b, pal, rng, t);
    return b.finish(Category::table, index);
}

}  // namespace partasm::pipeline::synth
