// Beds (legs, side and end rails, support slats, mattress, pillows, panel or slatted
// headboard, optional footboard) and benches (seat boards on two supports, four legs with
// optional stretchers or two panel legs, optional backrest).
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

SynthShape make_bed(ShapeBuilder& b, const Palette& pal, Rng& rng, int index) {
    const std::string frame = "bed/bed_frame", head = "bed/bed_frame/headboard", sleep = "bed/bed_sleep_area";
    const int size = rng.integer(0, 2);
    const double W = size == 0 ? rng.uniform(0.9, 1.05) : size == 1 ? rng.uniform(1.35, 1.6) : rng.uniform(1.75, 2.0);
    const double L = rng.uniform(1.95, 2.15);
    const double rh = rng.uniform(0.12, 0.25), rt = rng.uniform(0.025, 0.05);
    const double hl = rng.uniform(0.1, 0.3), ls = rng.uniform(0.05, 0.09);
    const auto rails = b.add_copies("side_rail", frame, make_box(Vec3(rt, rh, L)),
                                    {at(0.5 * W - 0.5 * rt, hl + 0.5 * rh, 0), at(-0.5 * W + 0.5 * rt, hl + 0.5 * rh, 0)},
                                    pal.wood);
    const auto ends = b.add_copies("end_rail", frame, make_box(Vec3(W - 2 * rt, rh, rt)),
                                   {at(0, hl + 0.5 * rh, -0.5 * L + 0.5 * rt), at(0, hl + 0.5 * rh, 0.5 * L - 0.5 * rt)},
                                   pal.wood);
    b.contact(rails, ends[0]);
    b.contact(rails, ends[1]);
    const double lx = 0.5 * W - 0.5 * ls, lz = 0.5 * L - 0.5 * ls;
    const bool round = rng.chance(0.4);
    const io::Mesh leg = round ? make_tapered_cylinder(0.5 * ls, 0.5 * ls, hl, rng.uniform(0.7, 1.0), segments(rng, 8, 24, 4))
                               : make_box(Vec3(ls, hl, ls));
    const double ly = round ? 0.0 : 0.5 * hl;
    const auto legs = b.add_copies("leg", frame, leg, {at(lx, ly, lz), at(-lx, ly, lz), at(-lx, ly, -lz), at(lx, ly, -lz)},
                                   pal.wood);
    b.contact(legs[0], rails[0]), b.contact(legs[3], rails[0]);
    b.contact(legs[1], rails[1]), b.contact(legs[2], rails[1]);
    b.contact(legs[0], ends[1]), b.contact(legs[1], ends[1]);
    b.contact(legs[2], ends[0]), b.contact(legs[3], ends[0]);

    const int head_kind = rng.weighted({0.15, 0.5, 0.35});  // none panel slatted
    static const char* heads[] = {"none", "panel", "slatted"};
    b.feature("headboard", heads[head_kind]);
    const bool foot = rng.chance(0.4);
    const bool two_pillows = W > 1.3 && rng.chance(0.8);
    const int head_parts = head_kind == 0 ? 0 : head_kind == 1 ? 1 : 4 + rng.integer(3, 6);
    const int fixed = b.part_count() + 1 + (two_pillows ? 2 : 1) + (foot ? 1 : 0) + head_parts;
    const int slats = std::clamp(rng.integer(3, 8), 1, std::max(1, 20 - fixed));

    const double recess = rng.uniform(0.03, 0.08), st = rng.uniform(0.015, 0.025), sw = rng.uniform(0.06, 0.1);
    const double ys = hl + rh - recess;
    std::vector<Affine> sa;
    const double z0 = -0.5 * L + rt, z1 = 0.5 * L - rt;
    for (int k = 0; k < slats; ++k) sa.push_back(at(0, ys - 0.5 * st, z0 + (z1 - z0) * (k + 0.5) / slats));
    const auto sl = b.add_copies("slat", frame, make_box(Vec3(W - 2 * rt, st, sw)), sa, pal.wood2);
    for (int s : sl) b.contact(rails, s);
    const double mh = rng.uniform(0.15, 0.3), mb = rng.uniform(0.02, 0.06);
    const int mattress = b.add("mattress", sleep,
                               make_rounded_box(Vec3(W - 2 * rt, mh, L - 2 * rt), rng.uniform(0.03, 0.08), mb,
                                                rng.integer(2, 5), rng.integer(2, 4)),
                               at(0, ys + 0.5 * mh, 0), pal.fabric);
    for (int s : sl) b.contact(mattress, s);
    const double pw = std::min(rng.uniform(0.5, 0.7), two_pillows ? 0.45 * W : 0.8 * W);
    const double ph = rng.uniform(0.08, 0.15), pd = rng.uniform(0.33, 0.45);
    const double pz = z0 + mb + 0.03 + 0.5 * pd;
    std::vector<Affine> pa;
    if (two_pillows) pa = {at(-0.25 * W, ys + mh + 0.5 * ph, pz), at(0.25 * W, ys + mh + 0.5 * ph, pz)};
    else pa = {at(0, ys + mh + 0.5 * ph, pz)};
    const auto pillows = b.add_copies("pillow", sleep,
                                      make_rounded_box(Vec3(pw, ph, pd), rng.uniform(0.04, 0.1), rng.uniform(0.3, 0.45) * ph,
                                                       rng.integer(2, 4), rng.integer(2, 4)),
                                      pa, pal.fabric2);
    b.contact(pillows, mattress);

    const double hh = rng.uniform(0.8, 1.3);
    if (head_kind == 1) {
        const double ht = rng.uniform(0.03, 0.08);
        const int hb = b.add("headboard_panel", head,
                             make_rounded_box(Vec3(W, ht, hh), rng.uniform(0.0, std::min(0.1, 0.9 * hl)), 0.0, 4, 0),
                             at(0, 0.5 * hh, -0.5 * L - 0.5 * ht) * rot(Vec3::UnitX(), 0.5 * 3.14159265358979323846),
                             pal.wood);
        b.contact(hb, ends[0]);
        b.contact(legs[2], hb), b.contact(legs[3], hb);
    } else if (head_kind == 2) {
        const double ps = rng.uniform(0.05, 0.09);
        const auto posts = b.add_copies("headboard_post", head, make_box(Vec3(ps, hh, ps)),
                                        {at(0.5 * W - 0.5 * ps, 0.5 * hh, -0.5 * L - 0.5 * ps),
                                         at(-0.5 * W + 0.5 * ps, 0.5 * hh, -0.5 * L - 0.5 * ps)},
                                        pal.wood);
        b.contact(posts[0], rails[0]);
        b.contact(posts[1], rails[1]);
        const double span = W - 2 * ps, dr = rng.uniform(0.5, 1.0) * ps;
        const double thr = rng.uniform(0.05, 0.1), gap = rng.uniform(0.0, 0.03);
        const double zr = -0.5 * L - 0.5 * dr;  // rails flush with the frame's head end
        const int top_rail = b.add("headboard_top_rail", head, make_box(Vec3(span, thr, dr)),
                                   at(0, hh - 0.5 * thr - gap, zr), pal.wood);
        const int bottom_rail = b.add("headboard_bottom_rail", head, make_box(Vec3(span, rh, dr)),
                                      at(0, hl + 0.5 * rh, zr), pal.wood);
        b.contact(posts, top_rail);
        b.contact(posts, bottom_rail);
        b.contact(bottom_rail, ends[0]);
        int n = head_parts - 4;
        const double y_lo = hl + rh, y_hi = hh - thr - gap;
        const double w = rng.uniform(0.04, 0.1);
        while (n > 1 && (span - n * w) / (n + 1) < 0.03) --n;
        const double g = (span - n * w) / (n + 1);
        std::vector<Affine> where;
        for (int k = 0; k < n; ++k) where.push_back(at(-0.5 * span + g + 0.5 * w + k * (w + g), 0.5 * (y_lo + y_hi), zr));
        const auto hs = b.add_copies("headboard_slat", head, make_box(Vec3(w, y_hi - y_lo, rng.uniform(0.5, 1.0) * dr)),
                                     where, pal.wood);
        for (int id : hs) {
            b.contact(id, top_rail);
            b.contact(id, bottom_rail);
        }
    }
    if (foot) {
        b.feature("footboard", "footboard");
        const double ft = rng.uniform(0.03, 0.06), fh = rng.uniform(hl + rh + 0.05, std::max(hl + rh + 0.1, 0.7));
        const int fb = b.add("footboard", frame, make_box(Vec3(W, fh, ft)), at(0, 0.5 * fh, 0.5 * L + 0.5 * ft), pal.wood);
        b.contact(fb, ends[1]);
        b.contact(legs[0], fb), b.contact(legs[1], fb);
    }
    return b.finish(Category::bed, index);
}


SynthShape make_bench(ShapeBuilder& b, const Palette& pal, Rng& rng, int index) {
    const std::string seat_path = "bench/bench_seat", base_path = "bench/bench_base", back_path = "bench/bench_back";
    const double Lb = rng.uniform(0.9, 1.8), Db = rng.uniform(0.3, 0.45), Hb = rng.uniform(0.42, 0.48);
    const int n = rng.integer(1, 5);
    const double bt = rng.uniform(0.02, 0.04), gap = n > 1 ? rng.uniform(0.005, 0.015) : 0.0;
    const double bw = (Db - (n - 1) * gap) / n;
    std::vector<Affine> ba;
    for (int k = 0; k < n; ++k) ba.push_back(at(0, Hb - 0.5 * bt, -0.5 * Db + 0.5 * bw + k * (bw + gap)));
    const auto boards = b.add_copies("seat_board", seat_path,
                                     make_rounded_box(Vec3(Lb, bt, bw), rng.uniform(0.0, 0.3) * bw, 0.0, 3, 0), ba,
                                     pal.wood);
    const double sw = rng.uniform(0.04, 0.07), sh = rng.uniform(0.04, 0.08);
    const double xs = 0.5 * Lb - rng.uniform(0.05, 0.2) - 0.5 * sw;
    const double ysup = Hb - bt - 0.5 * sh;
    const auto sup = b.add_copies("seat_support", base_path, make_box(Vec3(sw, sh, Db)),
                                  {at(xs, ysup, 0), at(-xs, ysup, 0)}, pal.wood2);
    for (int id : boards) b.contact(sup, id);
    const double yl = Hb - bt - sh;
    const bool panel = rng.chance(0.35);
    b.feature("legs", panel ? "panel" : "four_legs");
    if (panel) {
        const auto p = b.add_copies("leg_panel", base_path, make_box(Vec3(sw, yl, Db * rng.uniform(0.8, 1.0))),
                                    {at(xs, 0.5 * yl, 0), at(-xs, 0.5 * yl, 0)}, pal.wood2);
        b.contact(p[0], sup[0]);
        b.contact(p[1], sup[1]);
    } else {
        const double ls = rng.uniform(0.6, 1.0) * sw, li = rng.uniform(0.0, 0.03);
        const double lz = 0.5 * Db - li - 0.5 * ls;
        const auto legs = b.add_copies("leg", base_path, make_box(Vec3(ls, yl, ls)),
                                       {at(xs, 0.5 * yl, lz), at(-xs, 0.5 * yl, lz), at(-xs, 0.5 * yl, -lz),
                                        at(xs, 0.5 * yl, -lz)},
                                       pal.wood2);
        b.contact(legs[0], sup[0]), b.contact(legs[3], sup[0]);
        b.contact(legs[1], sup[1]), b.contact(legs[2], sup[1]);
        if (rng.chance(0.5)) {
            const double st = rng.uniform(0.5, 0.8) * ls, hs = rng.uniform(0.08, 0.2);
            const auto s = b.add_copies("stretcher", base_path, make_box(Vec3(2 * (xs - 0.5 * ls), st, st)),
                                        {at(0, hs, lz), at(0, hs, -lz)}, pal.wood2);
            b.contact(s[0], legs[0]), b.contact(s[0], legs[1]);
            b.contact(s[1], legs[2]), b.contact(s[1], legs[3]);
        }
    }
    if (rng.chance(0.4) && bw >= 0.03) {
        b.feature("backrest", "backrest");
        const double pw = rng.uniform(0.04, 0.06), pd = std::min(rng.uniform(0.03, 0.05), bw);
        const double hbk = rng.uniform(0.3, 0.45);
        const double xp = 0.5 * Lb - rng.uniform(0.0, 0.1) - 0.5 * pw;
        const double zp = -0.5 * Db + 0.5 * pd;
        const auto posts = b.add_copies("back_post", back_path, make_box(Vec3(pw, hbk, pd)),
                                        {at(xp, Hb + 0.5 * hbk, zp), at(-xp, Hb + 0.5 * hbk, zp)}, pal.wood);
        b.contact(posts, boards[0]);
        const int m = rng.integer(2, 3);
        const double bh = rng.uniform(0.05, 0.1), span = 2 * xp - pw;
        std::vector<Affine> where;
        const double y0 = Hb + 0.1 + 0.5 * bh, y1 = Hb + hbk - 0.5 * bh - rng.uniform(0.0, 0.03);
        for (int k = 0; k < m; ++k) where.push_back(at(0, y0 + (y1 - y0) * k / (m - 1), zp));
        const auto bb = b.add_copies("back_board", back_path, make_box(Vec3(span, bh, std::min(pd, rng.uniform(0.015, 0.03)))),
                                     where, pal.wood);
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
