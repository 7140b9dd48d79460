// Beds (legs, side and end rails, support slats, mattress, pillows, panel or slatted
// headboard, optional footboard) and benches (seat boards on two supports, four legs with
// optional stretchers or two panel legs, optional backrest).
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

const std::string kFramePath = "bed/bed_frame", kHeadPath = "bed/bed_frame/headboard",
                  kSleepPath = "bed/bed_sleep_area";

/// The bed frame: its size, the rails (side, then end) and the four legs under the end rails.
struct BedFrame {
    double W = 0, L = 0, rt = 0, rh = 0, recess = 0, st = 0, sw = 0, hl = 0, ys = 0;
    bool wide = false;
    std::vector<int> side;   // two side rails, then the centre rail of wide beds
    std::vector<int> rails;  // the two side rails
    std::vector<int> ends;   // head end, foot end
    std::vector<int> legs;
};

/// Legs, side and end rails (and the centre rail of wide beds).
BedFrame add_bed_frame(ShapeBuilder& b, const Palette& pal, Rng& rng) {
    BedFrame f;
    const int size = rng.integer(0, 2);
    double& W = f.W;
    W = size == 0   ? rng.uniform(0.9, 1.05)
        : size == 1 ? rng.uniform(1.35, 1.6)
                    : rng.uniform(1.75, 2.0);
    const double L = f.L = rng.uniform(1.95, 2.15);
    const double rt = f.rt = rng.uniform(0.025, 0.05);
    // End rails (width W) vs side rails (L - 2 rt): king-size beds stay clearly narrower.
    W = keep_apart(W, L - 2 * rt, 0.15, rng, -1);
    const bool wide = f.wide = W > 1.25;
    const double rh = f.rh = rng.uniform(wide ? 0.14 : 0.18, 0.3);
    const double recess = f.recess = rng.uniform(0.03, 0.08);
    f.st = rng.uniform(0.015, 0.025), f.sw = rng.uniform(0.06, 0.09);
    const double hl = f.hl = rng.uniform(std::max(0.1, recess + 0.02), 0.3),
                 ls = rng.uniform(0.05, 0.09);
    // End rails span the full width; side rails run between them. Wide beds have a centre
    // rail cut like the side rails, set lower by the slat recess, and two rows of slats.
    const double Ls = L - 2 * rt;
    std::vector<std::string> rail_labels{"side_rail", "side_rail"};
    std::vector<Affine> rail_at{at(0.5 * W - 0.5 * rt, hl + 0.5 * rh, 0),
                                at(-0.5 * W + 0.5 * rt, hl + 0.5 * rh, 0)};
    const double ys = f.ys = hl + rh - recess;  // slat tops, mattress bottom
    if (wide) {
        rail_labels.push_back("center_rail");
        rail_at.push_back(at(0, ys - 0.5 * rh, 0));
    }
    const auto side = f.side =
        b.add_copies(rail_labels, kFramePath, make_box(Vec3(rt, rh, Ls)), rail_at, pal.wood);
    const std::vector<int>& rails = f.rails = {side[0], side[1]};
    const auto ends = f.ends = b.add_copies(
        "end_rail", kFramePath, make_box(Vec3(W, rh, rt)),
        {at(0, hl + 0.5 * rh, -0.5 * L + 0.5 * rt), at(0, hl + 0.5 * rh, 0.5 * L - 0.5 * rt)},
        pal.wood);
    b.contact(side, ends[0]);
    b.contact(side, ends[1]);
    const double lx = 0.5 * W - 0.5 * ls, lz = 0.5 * L - 0.5 * ls;
    const bool round = rng.chance(0.4);
    const io::Mesh leg = round
                             ? make_tapered_cylinder(0.5 * ls, 0.5 * ls, hl, rng.uniform(0.7, 1.0),
                                                     segments(rng, 8, 24, 4))
                             : make_box(Vec3(ls, hl, ls));
    const double ly = round ? 0.0 : 0.5 * hl;
    const auto legs = f.legs = b.add_copies(
        "leg", kFramePath, leg,
        {at(lx, ly, lz), at(-lx, ly, lz), at(-lx, ly, -lz), at(lx, ly, -lz)}, pal.wood);
    b.contact(legs[0], ends[1]), b.contact(legs[1], ends[1]);
    b.contact(legs[2], ends[0]), b.contact(legs[3], ends[0]);
    // A leg's top may reach under the side rail (thick legs, thin end rails).
    b.contact_if_touching(legs[0], rails[0]), b.contact_if_touching(legs[3], rails[0]);
    b.contact_if_touching(legs[1], rails[1]), b.contact_if_touching(legs[2], rails[1]);
    return f;
}

/// per_row support slats in one row (two rows on wide beds) on the rails; returns the slats.
std::vector<int> add_slats(ShapeBuilder& b, const Palette& pal, const BedFrame& f, int per_row,
                           double slat_len) {
    const double L = f.L, rt = f.rt, ys = f.ys, st = f.st;
    const bool wide = f.wide;
    const int rows = wide ? 2 : 1;
    std::vector<Affine> sa;
    const double z0 = -0.5 * L + rt, z1 = 0.5 * L - rt;
    for (int r = 0; r < rows; ++r) {
        const double x = wide ? (r == 0 ? 1.0 : -1.0) * (0.5 * rt + 0.5 * slat_len) : 0.0;
        for (int k = 0; k < per_row; ++k)
            sa.push_back(at(x, ys - 0.5 * st, z0 + (z1 - z0) * (k + 0.5) / per_row));
    }
    const auto sl =
        b.add_copies("slat", kFramePath, make_box(Vec3(slat_len, st, f.sw)), sa, pal.wood2);
    for (std::size_t k = 0; k < sl.size(); ++k) {
        if (wide) {
            b.contact(f.rails[k < static_cast<std::size_t>(per_row) ? 0 : 1], sl[k]);
            b.contact(f.side[2], sl[k]);
        } else {
            b.contact(f.rails, sl[k]);
        }
    }
    return sl;
}

/// The mattress on the slats and one or two pillows (or bolsters) on it.
void add_bedding(ShapeBuilder& b, const Palette& pal, Rng& rng, const BedFrame& f,
                 const std::vector<int>& sl, bool two_pillows) {
    const double W = f.W, L = f.L, rt = f.rt, ys = f.ys;
    const double z0 = -0.5 * L + rt;
    // The mattress's bottom bevel stays below the rails' tops, so its flat sides touch them.
    const double mh = rng.uniform(0.15, 0.3),
                 mb = std::min(rng.uniform(0.02, 0.06), f.recess - 0.008);
    const int mattress =
        b.add("mattress", kSleepPath,
              make_rounded_box(Vec3(W - 2 * rt, mh, L - 2 * rt), rng.uniform(0.03, 0.08), mb,
                               rng.integer(2, 5), rng.integer(2, 4)),
              at(0, ys + 0.5 * mh, 0), pal.fabric);
    for (int s : sl) b.contact(mattress, s);
    if (f.wide) b.contact(f.side[2], mattress);
    b.contact(f.rails, mattress);
    b.contact(f.ends, mattress);
    const double pw = std::min(rng.uniform(0.5, 0.7), two_pillows ? 0.45 * W : 0.8 * W);
    const double ph = rng.uniform(0.08, 0.15), pd = rng.uniform(0.33, 0.45);
    const double pz = z0 + mb + 0.03 + 0.5 * pd;
    std::vector<Affine> pa;
    if (two_pillows)
        pa = {at(-0.25 * W, ys + mh + 0.5 * ph, pz), at(0.25 * W, ys + mh + 0.5 * ph, pz)};
    else
        pa = {at(0, ys + mh + 0.5 * ph, pz)};
    // Pillows, or bolsters: capsules lying across the bed (a ring vertex points straight
    // down, so the bolster touches the mattress along a line).
    const bool bolster = rng.chance(0.3);
    b.feature("pillow", bolster ? "bolster" : "pillow");
    const io::Mesh pillow_mesh =
        bolster
            ? transformed(
                  make_capsule(0.5 * ph, pw - ph, segments(rng, 12, 24, 4), 2 * rng.integer(3, 5)),
                  rot(Vec3::UnitZ(), 0.5 * 3.14159265358979323846))
            : make_rounded_box(Vec3(pw, ph, pd), rng.uniform(0.04, 0.1),
                               rng.uniform(0.3, 0.45) * ph, rng.integer(2, 4), rng.integer(2, 4));
    if (bolster)
        for (Affine& a : pa) a.translation().z() = z0 + mb + 0.03 + 0.5 * ph;
    const auto pillows =
        b.add_copies(bolster ? "bolster" : "pillow", kSleepPath, pillow_mesh, pa, pal.fabric2);
    b.contact(pillows, mattress);
}

/// A panel headboard of height hh behind the head end rail.
void add_panel_headboard(ShapeBuilder& b, const Palette& pal, Rng& rng, const BedFrame& f,
                         double hh) {
    const double W = f.W, L = f.L;
    const double ht = rng.uniform(0.03, 0.08);
    const int hb = b.add(
        "headboard_panel", kHeadPath,
        make_rounded_box(Vec3(W, ht, hh), rng.uniform(0.0, std::min(0.1, 0.9 * f.hl)), 0.0, 4, 0),
        at(0, 0.5 * hh, -0.5 * L - 0.5 * ht) * rot(Vec3::UnitX(), 0.5 * 3.14159265358979323846),
        pal.wood);
    b.contact(hb, f.ends[0]);
    b.contact_if_touching(f.legs[2], hb), b.contact_if_touching(f.legs[3], hb);  // rounded corners
}

/// A slatted headboard of head_parts parts: two posts, a cap rail and head_parts - 3 slats.
void add_slatted_headboard(ShapeBuilder& b, const Palette& pal, Rng& rng, const BedFrame& f,
                           int head_parts, double slat_len) {
    const double W = f.W, L = f.L;
    const std::vector<int>& ends = f.ends;
    const std::vector<int>& legs = f.legs;
    // Two posts under a cap rail that overhangs them; slats hang from the cap down to the
    // end rail's top edge, flush with the frame's head end.
    const double ps = rng.uniform(0.05, 0.09), oh = rng.uniform(0.04, 0.08);
    const double thr = rng.uniform(0.04, 0.07), cap_w = W + 2 * oh, cap_d = ps + 0.02;
    auto far = [](double a, double c, double gap) {
        return std::abs(a - c) >= gap * 0.5 * (a + c);
    };
    double hp = rng.uniform(0.8, 1.3);  // post height
    // Posts, slats and cap of clearly different lengths (and slats unlike the bed's).
    const double y_lo = f.hl + f.rh;
    for (int tries = 0; tries < 12 && !(far(hp, cap_w, 0.2) && far(hp - y_lo, cap_w, 0.2) &&
                                        far(hp - y_lo, slat_len, 0.2));
         ++tries)
        hp = rng.uniform(0.8, 1.3);
    const auto posts = b.add_copies("headboard_post", kHeadPath, make_box(Vec3(ps, hp, ps)),
                                    {at(0.5 * W - 0.5 * ps, 0.5 * hp, -0.5 * L - 0.5 * ps),
                                     at(-0.5 * W + 0.5 * ps, 0.5 * hp, -0.5 * L - 0.5 * ps)},
                                    pal.wood);
    b.contact(posts, ends[0]);
    b.contact(posts[0], legs[3]), b.contact(posts[1], legs[2]);
    const int cap = b.add("headboard_cap", kHeadPath, make_box(Vec3(cap_w, thr, cap_d)),
                          at(0, hp + 0.5 * thr, -0.5 * L - 0.5 * cap_d), pal.wood);
    b.contact(posts, cap);
    const double span = W - 2 * ps, dr = rng.uniform(0.5, 1.0) * ps;
    const double zr = -0.5 * L - 0.5 * dr;
    int n = head_parts - 3;
    const double y_hi = hp;
    const double w = rng.uniform(0.04, 0.1);
    while (n > 1 && (span - n * w) / (n + 1) < 0.03) --n;
    const double g = (span - n * w) / (n + 1);
    std::vector<Affine> where;
    for (int k = 0; k < n; ++k)
        where.push_back(at(-0.5 * span + g + 0.5 * w + k * (w + g), 0.5 * (y_lo + y_hi), zr));
    const auto hs = b.add_copies("headboard_slat", kHeadPath, make_box(Vec3(w, y_hi - y_lo, dr)),
                                 where, pal.wood);
    for (int id : hs) {
        b.contact(id, cap);
        b.contact_if_touching(id, ends[0]);  // along the rail's top back edge
    }
}

SynthShape make_bed(ShapeBuilder& b, const Palette& pal, Rng& rng, int index) {
    const BedFrame f = add_bed_frame(b, pal, rng);
    const double W = f.W, L = f.L, rt = f.rt, hl = f.hl, rh = f.rh;
    const bool wide = f.wide;

    const int head_kind =
        pick_feature(b, rng, "headboard", {0.15, 0.5, 0.35}, {"none", "panel", "slatted"});
    const bool foot = rng.chance(0.4);
    const bool two_pillows = W > 1.3 && rng.chance(0.8);
    int head_parts = head_kind == 0 ? 0 : head_kind == 1 ? 1 : 3 + rng.integer(3, 6);
    const int rows = wide ? 2 : 1;
    // Part budget (<= 20): at least two slats per row; a slatted headboard gives up slats first.
    const int others = b.part_count() + 1 + (two_pillows ? 2 : 1) + (foot ? 1 : 0);
    if (head_kind == 2) head_parts = std::clamp(20 - others - 2 * rows, 5, head_parts);
    const int fixed = others + head_parts;
    const int per_row =
        std::clamp(rng.integer(3, wide ? 4 : 8), 1, std::max(1, (20 - fixed) / rows));

    const double slat_len = wide ? 0.5 * (W - 3 * rt) : W - 2 * rt;
    const std::vector<int> sl = add_slats(b, pal, f, per_row, slat_len);
    add_bedding(b, pal, rng, f, sl, two_pillows);

    const double hh = rng.uniform(0.8, 1.3);
    if (head_kind == 1)
        add_panel_headboard(b, pal, rng, f, hh);
    else if (head_kind == 2)
        add_slatted_headboard(b, pal, rng, f, head_parts, slat_len);
    if (foot) {
        b.feature("footboard", "footboard");
        const double ft = rng.uniform(0.03, 0.06),
                     fh = rng.uniform(hl + rh + 0.05, std::max(hl + rh + 0.1, 0.7));
        const int fb = b.add("footboard", kFramePath, make_box(Vec3(W, fh, ft)),
                             at(0, 0.5 * fh, 0.5 * L + 0.5 * ft), pal.wood);
        b.contact(fb, f.ends[1]);
        b.contact(f.legs[0], fb), b.contact(f.legs[1], fb);
    }
    return b.finish(Category::bed, index);
}

SynthShape make_bench(ShapeBuilder& b, const Palette& pal, Rng& rng, int index) {
    const std::string seat_path = "bench/bench_seat", base_path = "bench/bench_base",
                      back_path = "bench/bench_back";
    const double Lb = rng.uniform(0.9, 1.8), Hb = rng.uniform(0.42, 0.48);
    const int n = rng.integer(1, 5);
    const double bt = rng.uniform(0.02, 0.04);
    const double sw = rng.uniform(0.04, 0.07), sh = rng.uniform(0.04, 0.08);
    // Seat supports (depth Db) vs legs (height yl).
    const double yl = Hb - bt - sh;
    const double Db = keep_apart(rng.uniform(0.3, 0.45), yl, 0.2, rng);
    const double gap = n > 1 ? rng.uniform(0.005, 0.015) : 0.0;
    const double bw = (Db - (n - 1) * gap) / n;
    std::vector<Affine> ba;
    for (int k = 0; k < n; ++k)
        ba.push_back(at(0, Hb - 0.5 * bt, -0.5 * Db + 0.5 * bw + k * (bw + gap)));
    const auto boards = b.add_copies(
        "seat_board", seat_path,
        make_rounded_box(Vec3(Lb, bt, bw), rng.uniform(0.0, 0.3) * bw, 0.0, 3, 0), ba, pal.wood);
    const double xs = 0.5 * Lb - rng.uniform(0.05, 0.2) - 0.5 * sw;
    const double ysup = Hb - bt - 0.5 * sh;
    const auto sup = b.add_copies("seat_support", base_path, make_box(Vec3(sw, sh, Db)),
                                  {at(xs, ysup, 0), at(-xs, ysup, 0)}, pal.wood2);
    for (int id : boards) b.contact(sup, id);
    const bool panel = rng.chance(0.35);
    b.feature("legs", panel ? "panel" : "four_legs");
    if (panel) {
        const auto p =
            b.add_copies("leg_panel", base_path, make_box(Vec3(sw, yl, Db * rng.uniform(0.8, 1.0))),
                         {at(xs, 0.5 * yl, 0), at(-xs, 0.5 * yl, 0)}, pal.wood2);
        b.contact(p[0], sup[0]);
        b.contact(p[1], sup[1]);
    } else {
        const double ls = rng.uniform(0.6, 1.0) * sw, li = rng.uniform(0.0, 0.03);
        const double lz = 0.5 * Db - li - 0.5 * ls;
        const auto legs = b.add_copies("leg", base_path, make_box(Vec3(ls, yl, ls)),
                                       {at(xs, 0.5 * yl, lz), at(-xs, 0.5 * yl, lz),
                                        at(-xs, 0.5 * yl, -lz), at(xs, 0.5 * yl, -lz)},
                                       pal.wood2);
        b.contact(legs[0], sup[0]), b.contact(legs[3], sup[0]);
        b.contact(legs[1], sup[1]), b.contact(legs[2], sup[1]);
        if (rng.chance(0.5)) {
            const double st = rng.uniform(0.5, 0.8) * ls, hs = rng.uniform(0.08, 0.2);
            const auto s =
                b.add_copies("stretcher", base_path, make_box(Vec3(2 * (xs - 0.5 * ls), st, st)),
                             {at(0, hs, lz), at(0, hs, -lz)}, pal.wood2);
            b.contact(s[0], legs[0]), b.contact(s[0], legs[1]);
            b.contact(s[1], legs[2]), b.contact(s[1], legs[3]);
        }
    }
    if (rng.chance(0.4) && bw >= 0.03) {
        b.feature("backrest", "backrest");
        const double pw = rng.uniform(0.04, 0.06), pd = std::min(rng.uniform(0.03, 0.05), bw);
        const double hbk =
            keep_apart(keep_apart(rng.uniform(0.3, 0.45), Db, 0.2, rng), yl, 0.2, rng, 1);
        const double xp = 0.5 * Lb - rng.uniform(0.0, 0.1) - 0.5 * pw;
        const double zp = -0.5 * Db + 0.5 * pd;
        const auto posts =
            b.add_copies("back_post", back_path, make_box(Vec3(pw, hbk, pd)),
                         {at(xp, Hb + 0.5 * hbk, zp), at(-xp, Hb + 0.5 * hbk, zp)}, pal.wood);
        b.contact(posts, boards[0]);
        int m = rng.integer(2, 3);
        const double bh = std::min(rng.uniform(0.05, 0.1), 0.5 * (hbk - 0.15)), span = 2 * xp - pw;
        std::vector<Affine> where;
        const double y0 = Hb + 0.1 + 0.5 * bh, y1 = Hb + hbk - 0.5 * bh - rng.uniform(0.0, 0.03);
        while (m > 2 && (y1 - y0) / (m - 1) < bh + 0.02) --m;
        for (int k = 0; k < m; ++k) where.push_back(at(0, y0 + (y1 - y0) * k / (m - 1), zp));
        const auto bb = b.add_copies(
            "back_board", back_path,
            make_box(Vec3(span, bh, std::min(pd, rng.uniform(0.015, 0.03)))), where, pal.wood);
        for (int id : bb) b.contact(posts, id);
    }
    return b.finish(Category::bed, index);
}

}  // namespace

SynthShape generate_bed(Rng& rng, int index) {
    const bool bench = rng.chance(0.4);
    ShapeBuilder b(bench ? "bench" : "bed");
    const Palette pal = make_palette(b, rng);
    b.feature("type", bench ? "bench" : "bed");
    return bench ? make_bench(b, pal, rng, index) : make_bed(b, pal, rng, index);
}

}  // namespace partasm::pipeline::synth
