// Sofas, loveseats and armchairs: a base frame on legs (or on the floor), two arms or none, a
// back panel, one to four seat cushions side by side, back cushions against the back panel or
// none, and throw pillows on the outer seat cushions. Upholstered parts are rounded boxes, so
// cushions meet their neighbours on the flat middles of their faces.
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

const std::string kFramePath = "sofa/sofa_frame", kArmPath = "sofa/sofa_frame/arm",
                  kSeatPath = "sofa/sofa_seat", kBackPath = "sofa/sofa_back";

/// A rounded box (upholstery) of size s: vertical edges rounded by `corner`, top and bottom
/// edges by `bevel`, both kept below a third of the faces they round so that every face keeps
/// a flat middle to touch its neighbours with.
io::Mesh cushion(const Vec3& s, double corner, double bevel, Rng& rng) {
    const double c = std::min(corner, 0.3 * std::min(s.x(), s.z()));
    const double v = std::min({bevel, 0.3 * s.y(), 0.9 * c});
    return make_rounded_box(s, c, v, rng.integer(2, 4), v > 0.0 ? rng.integer(1, 3) : 0);
}

}  // namespace

SynthShape generate_sofa(Rng& rng, int index) {
    ShapeBuilder b("sofa");
    const Palette pal = make_palette(b, rng);
    const int type = pick_feature(b, rng, "type", {0.3, 0.3, 0.4}, {"armchair", "loveseat", "sofa"});
    const int n = type == 0 ? 1 : type == 1 ? 2 : rng.integer(3, 4);  // seat cushions
    const int arm_kind = pick_feature(b, rng, "arms", {0.2, 0.4, 0.4}, {"none", "box", "rounded"});
    const int leg_kind = pick_feature(b, rng, "legs", {0.25, 0.25, 0.25, 0.25},
                                      {"none", "round", "square", "tapered"});
    const bool back_cushions = rng.chance(0.65);
    b.feature("back_cushions", back_cushions ? "cushions" : "none");

    // Sizes: seat cushion width cw, arms aw wide, depth D; base frame hf high on legs hl high.
    // (four-seaters stay under 2.6 m.)
    const double cw = n == 4 ? rng.uniform(0.45, 0.52) : n == 3 ? rng.uniform(0.48, 0.6)
                                                                : rng.uniform(0.5, 0.7);
    const double aw = arm_kind == 0 ? 0.0 : rng.uniform(0.1, 0.24);
    const double W = n * cw + 2 * aw;
    const double D = rng.uniform(0.75, 1.0);
    const double hl = leg_kind == 0 ? 0.0 : rng.uniform(0.06, 0.18);
    const double hf = rng.uniform(0.12, 0.22);
    const double yb = hl + hf;  // the base frame's top: cushions, arms and back stand on it
    const double ch = rng.uniform(0.1, 0.18);
    const double bt = rng.uniform(0.1, 0.2);  // back panel thickness
    const double bct = back_cushions ? rng.uniform(0.12, 0.2) : 0.0;
    const double dc = D - bt - bct;  // seat cushion depth
    const double hbk = rng.uniform(0.45, 0.7);  // back panel height above the base frame
    const double soft = rng.uniform(0.01, 0.06), bevel = rng.uniform(0.0, 0.04);

    const int base = b.add("base_frame", kFramePath, cushion(Vec3(W, hf, D), soft, 0.0, rng),
                           at(0, hl + 0.5 * hf, 0), pal.fabric);

    std::vector<int> arms;
    if (arm_kind != 0) {
        // Arms stand on the base frame's ends, the full depth; rounded arms are upholstered.
        double ha = rng.uniform(0.15, 0.32);
        ha = keep_apart(ha, hbk, 0.25, rng, -1);
        const io::Mesh arm = arm_kind == 1 ? make_box(Vec3(aw, ha, D))
                                           : cushion(Vec3(aw, ha, D), soft, 0.5 * aw, rng);
        arms = b.add_copies("arm", kArmPath, arm,
                            {at(0.5 * W - 0.5 * aw, yb + 0.5 * ha, 0),
                             at(-0.5 * W + 0.5 * aw, yb + 0.5 * ha, 0)},
                            pal.fabric);
        b.contact(arms, base);
    }
    const bool soft_arms = arm_kind == 2;

    // The back panel between the arms at the rear, on the base frame.
    const double wi = W - 2 * aw;
    const int back = b.add("back_panel", kBackPath, make_box(Vec3(wi, hbk, bt)),
                           at(0, yb + 0.5 * hbk, -0.5 * D + 0.5 * bt), pal.fabric);
    b.contact(back, base);
    for (int a : arms) {
        if (soft_arms)
            b.contact_if_touching(a, back);  // a rounded arm's rear edge may miss a thin panel
        else
            b.contact(a, back);
    }

    // Seat cushions, flush with the front, side by side between the arms.
    std::vector<Affine> seat_at;
    for (int k = 0; k < n; ++k)
        seat_at.push_back(at(-0.5 * wi + (k + 0.5) * cw, yb + 0.5 * ch, 0.5 * D - 0.5 * dc));
    const io::Mesh seat_mesh = cushion(Vec3(cw, ch, dc), soft, bevel, rng);
    const auto seats = b.add_copies("seat_cushion", kSeatPath, seat_mesh, seat_at, pal.fabric2);
    b.contact(seats, base);
    for (int k = 0; k + 1 < n; ++k) b.contact_if_touching(seats[k], seats[k + 1]);
    if (!arms.empty()) {
        b.contact_if_touching(seats.front(), arms[1]);
        b.contact_if_touching(seats.back(), arms[0]);
    }
    if (!back_cushions) b.contact_if_touching(seats, back);

    // Back cushions: one per seat cushion, on the base frame against the back panel; clearly
    // unlike the seat cushions in size (the geometry stage would take them for copies).
    std::vector<int> backs;
    double hbc = 0.0;
    if (back_cushions) {
        hbc = keep_apart(rng.uniform(0.35, 0.55), dc, 0.25, rng, 1);
        // An armchair's back panel is as wide as its back cushion: keep them apart in height.
        if (n == 1) hbc = keep_apart(hbc, hbk, 0.3, rng, -1);
        std::vector<Affine> back_at;
        for (int k = 0; k < n; ++k)
            back_at.push_back(at(-0.5 * wi + (k + 0.5) * cw, yb + 0.5 * hbc,
                                 -0.5 * D + bt + 0.5 * bct));
        backs = b.add_copies("back_cushion", kBackPath,
                             cushion(Vec3(cw, hbc, bct), soft, bevel, rng), back_at, pal.fabric2);
        b.contact(backs, base);
        for (int id : backs) b.contact_if_touching(id, back);
        for (int k = 0; k < n; ++k) b.contact_if_touching(backs[k], seats[k]);
        for (int k = 0; k + 1 < n; ++k) b.contact_if_touching(backs[k], backs[k + 1]);
        if (!arms.empty()) {
            b.contact_if_touching(backs.front(), arms[1]);
            b.contact_if_touching(backs.back(), arms[0]);
        }
    }

    // Throw pillows on the outer seat cushions, leaning on what is behind them (upright).
    if (rng.chance(0.5) && dc > 0.35) {
        b.feature("pillows", "pillows");
        const double pw = rng.uniform(0.32, std::min(0.45, cw - 0.04));
        const double ph = pw * rng.uniform(0.85, 1.0), pd = rng.uniform(0.08, 0.13);
        const double zp = 0.5 * D - dc + 0.5 * pd;  // against the back cushions or the panel
        const double xp = 0.5 * wi - 0.5 * cw;       // centred on the outer cushions
        const io::Mesh pillow = cushion(Vec3(pw, ph, pd), 0.4 * pd, 0.3 * pd, rng);
        std::vector<Affine> pa;
        if (n == 1)
            pa = {at(0, yb + ch + 0.5 * ph, zp)};
        else
            pa = {at(xp, yb + ch + 0.5 * ph, zp), at(-xp, yb + ch + 0.5 * ph, zp)};
        const auto pillows = b.add_copies("pillow", kBackPath, pillow, pa, pal.fabric);
        b.contact(pillows[0], seats.back());
        if (pillows.size() > 1) b.contact(pillows[1], seats.front());
        // Each pillow leans on the back cushion behind it, or on the back panel.
        b.contact_if_touching(pillows[0], back_cushions ? backs.back() : back);
        if (pillows.size() > 1) b.contact_if_touching(pillows[1], back_cushions ? backs.front() : back);
    }

    // Legs under the base frame's corners (long sofas: two more in the middle).
    if (leg_kind != 0) {
        const double ls = rng.uniform(0.035, 0.07), inset = rng.uniform(0.02, 0.08) + soft;
        const double lx = 0.5 * W - inset - 0.5 * ls, lz = 0.5 * D - inset - 0.5 * ls;
        io::Mesh leg;
        if (leg_kind == 1)
            leg = make_tapered_cylinder(0.5 * ls, 0.5 * ls, hl, 1.0, segments(rng, 8, 24, 4));
        else if (leg_kind == 2)
            leg = make_tapered_square(ls, ls, hl);
        else
            leg = make_tapered_square(ls * rng.uniform(0.5, 0.75), ls, hl);
        std::vector<Affine> la{at(lx, 0, lz), at(-lx, 0, lz), at(-lx, 0, -lz), at(lx, 0, -lz)};
        if (n >= 3) la.push_back(at(0, 0, lz)), la.push_back(at(0, 0, -lz));
        const auto legs = b.add_copies("leg", kFramePath, leg, la, pal.wood);
        b.contact(legs, base);
    }
    return b.finish(Category::sofa, index);
}

}  // namespace partasm::pipeline::synth
