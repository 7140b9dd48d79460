// Storage furniture: bookcases (shelves), cabinets (doors with handles, inner shelves) and
// drawer units (drawer fronts with one or two handles each), on a plinth, on legs or on the
// floor. Carcass: bottom panel, two side panels standing on it, top panel on the sides, thin
// back panel between the sides (since generator 1.4 a third of the bookcases are open shelving
// units without one, as many real flat-pack shelves are). Since generator 1.5 also TV units (a
// low carcass with an open compartment above a row of doors or drawers side by side) and lidded
// storage boxes (four walls round a bottom board, a lid cut like it). Since generator 1.6
// nightstands (two drawers), and the drawers of every nightstand and of half the other units are
// built of their panels where the 20-part budget and the sizes allow (add_drawer_boxes).
#include <algorithm>
#include <cmath>

#include "pipeline/synth/shape_builder.h"

namespace partasm::pipeline::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

const std::string kBodyPath = "storage/storage_body", kBasePath = "storage/storage_base",
                  kFrontPath = "storage/storage_front", kDrawerPath = "storage/drawer";

/// The unit's kind and outer size, board thicknesses, top style and base height.
struct StoragePlan {
    int kind = 0;       // the carcass's fronts: 0 shelves (bookcase), 1 doors, 2 drawers
    int base_kind = 0;  // none plinth legs
    bool overlay = false;
    bool open = false;  // no back panel (bookcases only)
    bool tv = false;    // a TV unit: fronts side by side under an open compartment (1.5)
    bool box = false;   // a lidded storage box instead of a carcass (1.5)
    bool nightstand = false;  // a small drawer unit: two drawers of panels (1.6)
    double W = 0, D = 0, H = 0, t = 0, tb = 0, bt = 0, ov = 0, tt = 0, hb = 0;
};

StoragePlan plan_storage(ShapeBuilder& b, Rng& rng) {
    StoragePlan p;
    // Since generator 1.3 also the proportions real rooms have beside the tall units: low, wide
    // sideboards and chests of drawers, and wardrobes up to 2.6 m wide (docs/dataset.md).
    const int type =
        pick_feature(b, rng, "type", {0.22, 0.2, 0.18, 0.15, 0.13, 0.12},
                     {"bookcase", "cabinet", "drawer_unit", "sideboard", "chest", "wardrobe"});
    const int kind = p.kind = type == 0 ? 0 : (type == 2 || type == 4) ? 2 : 1;
    double &W = p.W, &D = p.D, &H = p.H;
    if (type == 0)
        W = rng.uniform(0.6, 1.2), D = rng.uniform(0.25, 0.4), H = rng.uniform(0.9, 2.2);
    else if (type == 1)
        W = rng.uniform(0.5, 1.2), D = rng.uniform(0.35, 0.6), H = rng.uniform(0.6, 1.2);
    else if (type == 2)
        W = rng.uniform(0.4, 0.9), D = rng.uniform(0.4, 0.55), H = rng.uniform(0.5, 1.2);
    else if (type == 3)
        W = rng.uniform(1.0, 2.0), D = rng.uniform(0.35, 0.5), H = rng.uniform(0.45, 0.9);
    else if (type == 4)
        W = rng.uniform(0.8, 1.4), D = rng.uniform(0.4, 0.55), H = rng.uniform(0.5, 0.95);
    else
        W = rng.uniform(1.0, 2.6), D = rng.uniform(0.5, 0.65), H = rng.uniform(1.6, 2.4);
    // Back panel vs sides (width vs depth), sides vs boards (height vs width): low units stay
    // lower than wide, the others taller.
    const bool low = type == 3 || type == 4;
    if (kind != 0) W = keep_apart(W, D, 0.25, rng, kind == 1 ? 1 : 0);
    if (kind != 0) H = keep_apart(H, W, 0.25, rng, low ? -1 : 1);
    // Drawer units have no shelves, so their fronts touch only the bottom and top boards.
    p.t = rng.uniform(0.015, 0.025), p.tb = rng.uniform(0.015, 0.025),
    p.bt = rng.uniform(0.004, 0.008);
    // Top: an inset board between the sides (cut like the bottom panel and shelves, one copy
    // group), or an overlay top on the sides, thicker and overhanging.
    const bool overlay = p.overlay = rng.chance(0.5);
    b.feature("top", overlay ? "overlay" : "inset");
    p.ov = overlay ? rng.uniform(0.03, 0.07) : 0.0, p.tt = overlay ? rng.uniform(0.025, 0.04) : 0.0;

    const int base_kind = p.base_kind =
        pick_feature(b, rng, "base", {0.3, 0.4, 0.3}, {"none", "plinth", "legs"});
    p.hb = base_kind == 0 ? 0.0 : base_kind == 1 ? rng.uniform(0.07, 0.12) : rng.uniform(0.1, 0.2);
    // Generator 1.4: open shelving (no back panel), drawn last and for bookcases only, so that
    // the plan's other draws stay as 1.3 made them.
    p.open = kind == 0 && rng.chance(1.0 / 3.0);
    if (p.open) b.feature("open_back", "open_back");
    // Generator 1.5: TV units and storage boxes, drawn last and for sideboards and chests only, so
    // that bookcases, cabinets, drawer units and wardrobes stay as 1.4 made them (but where a
    // re-drawn attempt was a sideboard or chest, docs/dataset.md). A TV unit keeps
    // the sideboard's width, depth and base, is lower and open at the back; a box draws its own
    // sizes (add_box).
    if (type == 3 && rng.chance(0.5)) {
        p.tv = true;
        b.feature("type", "tv_unit");
        p.H = rng.uniform(0.38, 0.6);
        // Open at the back for the cables, as most are: a back panel as high as the unit is deep
        // would look like a copy of its boards to the geometry stage.
        p.open = true;
        b.feature("open_back", "open_back");
    } else if (type == 4 && rng.chance(0.5)) {
        p.box = true;
        b.feature("type", "box");
        b.feature("top", "none"), b.feature("base", "none");
    } else if (type == 2 && rng.chance(1.0 / 3.0)) {
        // Generator 1.6: a third of the drawer units become nightstands, small units of two
        // drawers whose boxes are built of their panels (add_drawer_boxes), as flat-pack
        // nightstands are: 0.4-0.65 m wide, 0.3-0.5 m deep, drawer fronts 0.14-0.26 m high.
        p.nightstand = true;
        b.feature("type", "nightstand");
        // Sized so that no board passes for another to the geometry stage (which compares
        // extents): drawn again, up to 256 times, until the sides, back panel, boards, fronts
        // and top differ (generate_shape re-draws the unit that still fails: 9 of 57 in 400
        // storage units).
        p.hb = std::min(p.hb, 0.15);
        double fh = 0;
        for (int attempt = 0; attempt < 256; ++attempt) {
            // Deep enough for a drawer box whose bottom is deeper than the fronts are high and
            // shallower than the boards (else the three would be alike).
            p.W = rng.uniform(0.4, 0.65);
            fh = rng.uniform(0.14, 0.26);
            p.D = rng.uniform(std::max(0.3, fh + 0.16), 0.5);
            const double iw = p.W - 2 * p.t, bd = p.D - p.bt, hs = 2 * fh;
            const std::vector<Vec3> boards{{p.t, hs, p.D},
                                           {iw, hs, p.bt},
                                           {iw, p.tb, bd},
                                           {p.W, fh, 0.018},
                                           {p.W + 2 * p.ov, p.tt, p.D + p.ov}};
            bool apart = true;
            for (std::size_t i = 0; i < boards.size(); ++i)
                for (std::size_t j = 0; j < i; ++j)
                    if (i != 4 || p.overlay)  // an inset top is one of the boards
                        apart = apart && !sizes_look_alike(boards[i], boards[j], 0.14);
            // ... and some depth of the drawer boxes gives a bottom unlike the boards, the back
            // panel and the fronts.
            bool deep = false;
            for (double r = 0.4; r <= 0.951 && !deep; r += 0.05) {
                const Vec3 bottom(iw - 0.016, 0.006, r * (bd - 0.01));
                deep = !sizes_look_alike(bottom, boards[2], 0.15) &&
                       !sizes_look_alike(bottom, boards[3], 0.15) &&
                       !sizes_look_alike(bottom, boards[1], 0.15);
            }
            if (apart && deep) break;
        }
        p.H = p.hb + p.tt + 2 * fh;
    }
    return p;
}

/// The carcass's parts: boards are the bottom panel, the shelves and (inset top) the top panel,
/// placed at board_at; `top` is the top panel, inset or overlay.
struct Carcass {
    std::vector<int> sides, boards;
    std::vector<Affine> board_at;
    int back = -1, bottom = -1, top = -1;
};

/// Two sides from the base to the top, boards and back panel between them, the top panel.
Carcass add_carcass(ShapeBuilder& b, const Palette& pal, Rng& rng, const StoragePlan& p) {
    Carcass c;
    const double W = p.W, D = p.D, H = p.H, t = p.t, tb = p.tb, bt = p.bt, ov = p.ov, tt = p.tt;
    const bool overlay = p.overlay;
    const double y0 = p.hb, y1 = H - tt, hs = y1 - y0;
    // Boards: width, depth, centre z (the full depth when there is no back panel).
    const double iw = W - 2 * t, bd = p.open ? D : D - bt, zb = p.open ? 0.0 : 0.5 * bt;
    c.sides = b.add_copies(
        "side_panel", kBodyPath, make_box(Vec3(t, hs, D)),
        {at(0.5 * W - 0.5 * t, y0 + 0.5 * hs, 0), at(-0.5 * W + 0.5 * t, y0 + 0.5 * hs, 0)},
        pal.wood);
    if (!p.open) {
        c.back = b.add("back_panel", kBodyPath, make_box(Vec3(iw, hs, bt)),
                       at(0, y0 + 0.5 * hs, -0.5 * D + 0.5 * bt), pal.wood2);
        b.contact(c.sides, c.back);
    }

    int shelves = 0;
    if (p.tv)
        shelves = 1;
    else if (p.kind == 0)
        shelves = std::clamp(static_cast<int>(hs / rng.uniform(0.25, 0.4)) - 1, 1, overlay ? 6 : 5);
    else if (p.kind == 1)
        shelves = rng.integer(0, 2);
    std::vector<std::string> labels{"bottom_panel"};
    c.board_at = {at(0, y0 + 0.5 * tb, zb)};
    for (int k = 1; k <= shelves; ++k) {
        labels.push_back("shelf");
        const double y = y0 + tb + (hs - (overlay ? 1 : 2) * tb) * k / (shelves + 1);
        c.board_at.push_back(at(0, y, zb));
    }
    if (!overlay) {
        labels.push_back("top_panel");
        c.board_at.push_back(at(0, y1 - 0.5 * tb, zb));
    }
    c.boards = b.add_copies(labels, kBodyPath, make_box(Vec3(iw, tb, bd)), c.board_at, pal.wood);
    c.bottom = c.boards.front();
    for (int id : c.boards) {
        b.contact(c.sides, id);
        if (c.back >= 0) b.contact(id, c.back);
    }
    c.top = overlay ? -1 : c.boards.back();
    if (overlay) {
        c.top = b.add("top_panel", kBodyPath, make_box(Vec3(W + 2 * ov, tt, D + ov)),
                      at(0, H - 0.5 * tt, 0.5 * ov), pal.wood);
        b.contact(c.sides, c.top);
        if (c.back >= 0) b.contact(c.back, c.top);
    }
    return c;
}

/// The drawer fronts a unit got (add_doors, add_drawer_fronts, add_tv_fronts), for the drawer
/// boxes behind them (add_drawer_boxes): each front's id, centre x and height range [lo, hi],
/// and their common width.
struct DrawerFronts {
    std::vector<int> ids;
    std::vector<double> x, lo, hi;
    double width = 0;
    void add(int id, double cx, double y0, double y1) {
        ids.push_back(id), x.push_back(cx), lo.push_back(y0), hi.push_back(y1);
    }
};

/// A plinth or four legs under the bottom panel (nothing for base_kind 0).
void add_storage_base(ShapeBuilder& b, const Palette& pal, Rng& rng, const StoragePlan& p,
                      const Carcass& c) {
    const double W = p.W, D = p.D, hb = p.hb;
    if (p.base_kind == 1) {
        const double pr = rng.uniform(0.04, 0.07);
        const int plinth = b.add("plinth", kBasePath, make_box(Vec3(W - 2 * pr, hb, D - pr)),
                                 at(0, 0.5 * hb, -0.5 * pr), pal.wood2);
        b.contact(plinth, c.bottom);
        if (c.back >= 0) b.contact(plinth, c.back);
        if (pr < p.t) b.contact(c.sides, plinth);
    } else if (p.base_kind == 2) {
        const double ls = rng.uniform(0.03, 0.06), li = rng.uniform(0.01, 0.05);
        const bool round = rng.chance(0.5);
        const double taper = rng.uniform(0.5, 1.0);
        const io::Mesh leg = round ? make_tapered_cylinder(0.5 * ls * taper, 0.5 * ls * taper, hb,
                                                           1.0 / taper, segments(rng, 8, 24, 4))
                                   : make_tapered_square(ls * taper, ls, hb);
        const double lx = 0.5 * W - li - 0.5 * ls, lz = 0.5 * D - li - 0.5 * ls;
        const auto legs = b.add_copies(
            "leg", kBasePath, leg, {at(lx, 0, lz), at(-lx, 0, lz), at(-lx, 0, -lz), at(lx, 0, -lz)},
            pal.wood2);
        b.contact(legs, c.bottom);
        b.contact_if_touching(legs[0], c.sides[0]), b.contact_if_touching(legs[3], c.sides[0]);
        b.contact_if_touching(legs[1], c.sides[1]), b.contact_if_touching(legs[2], c.sides[1]);
    }
}

/// Contacts of a front covering the height range [lo, hi] with the boards whose y range (of
/// thickness tb) meets it.
void contact_covered_boards(ShapeBuilder& b, const Carcass& c, double tb, int front, double lo,
                            double hi) {
    for (std::size_t k = 0; k < c.boards.size(); ++k) {
        const double y = c.board_at[k].translation().y();
        if (y + 0.5 * tb >= lo - 1e-9 && y - 0.5 * tb <= hi + 1e-9) b.contact(front, c.boards[k]);
    }
}

/// Cabinet fronts: one or two doors with handles, and a drawer above them.
DrawerFronts add_doors(ShapeBuilder& b, const Palette& pal, Rng& rng, const StoragePlan& p,
                       const Carcass& c) {
    const double W = p.W, D = p.D, H = p.H, tt = p.tt, hb = p.hb;
    const std::vector<int>& sides = c.sides;
    int doors = (W > 0.7 || rng.chance(0.3)) ? 2 : 1;
    // A door as wide as the carcass is deep would pass for a side panel.
    if (std::abs(W / doors - D) < 0.25 * 0.5 * (W / doors + D)) doors = 3 - doors;
    b.feature("doors", doors == 1 ? "one" : "two");
    // A drawer above the doors; always with one door, which would otherwise have the
    // extents of the back panel.
    const bool drawer = doors == 1 || rng.chance(0.3);
    const double fh = drawer ? rng.uniform(0.14, 0.22) : 0.0;
    const double dt = rng.uniform(0.015, 0.022), dw = W / doors, dh = H - tt - hb - fh;
    std::vector<Affine> where;
    for (int k = 0; k < doors; ++k)
        where.push_back(at(-0.5 * W + dw * (k + 0.5), hb + 0.5 * dh, 0.5 * D + 0.5 * dt));
    const auto d = b.add_copies("door", kFrontPath, make_box(Vec3(dw, dh, dt)), where, pal.wood2);
    if (doors == 2) b.contact(d[0], d[1]);
    bool knob = false;
    const io::Mesh handle = make_handle(rng, &knob);
    b.feature("handle", knob ? "knob" : "bar");
    const io::Mesh h = knob ? handle : transformed(handle, rot(Vec3::UnitZ(), 0.5 * kPi));
    std::vector<Affine> ha;
    const double hy = hb + dh * rng.uniform(0.45, 0.7);
    for (int k = 0; k < doors; ++k) {
        const double edge = doors == 1 ? 0.5 * W : 0.0;  // the edge that opens
        const double dir = (doors == 2 && k == 1) ? 1.0 : -1.0;
        ha.push_back(at(edge + dir * 0.05, hy, 0.5 * D + dt));
    }
    int drawer_front = -1;
    if (drawer) {
        drawer_front = b.add("drawer_front", kFrontPath, make_box(Vec3(W, fh, dt)),
                             at(0, hb + dh + 0.5 * fh, 0.5 * D + 0.5 * dt), pal.wood2);
        b.contact(sides, drawer_front);
        b.contact(d, drawer_front);
        b.contact(drawer_front, c.top);
        contact_covered_boards(b, c, p.tb, drawer_front, hb + dh, H - tt);
        // The doors' handle, turned horizontal for bars: one copy group.
        ha.push_back(at(0, hb + dh + 0.5 * fh, 0.5 * D + dt) *
                     (knob ? Affine::Identity() : rot(Vec3::UnitZ(), -0.5 * kPi)));
    }
    const auto hd = b.add_copies("handle", kFrontPath, h, ha, pal.metal);
    if (drawer) b.contact(hd.back(), drawer_front);
    for (int k = 0; k < doors; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        b.contact(hd[ku], d[ku]);
        b.contact(d[ku], sides[k == 0 ? 1u : 0u]);
        if (doors == 1) b.contact(d[ku], sides[0]);
        contact_covered_boards(b, c, p.tb, d[ku], hb,
                               hb + dh);  // board fronts are flush with the carcass
        if (!drawer) b.contact(d[ku], c.top);
    }
    DrawerFronts fronts;
    if (drawer) fronts.add(drawer_front, 0.0, hb + dh, H - tt), fronts.width = W;
    return fronts;
}

/// Drawer-unit fronts: n stacked drawer fronts, one or two handles each.
DrawerFronts add_drawer_fronts(ShapeBuilder& b, const Palette& pal, Rng& rng, const StoragePlan& p,
                               const Carcass& c) {
    const double W = p.W, D = p.D, H = p.H, tt = p.tt, hb = p.hb;
    const int n = p.nightstand ? 2 : rng.integer(2, 5);
    const double dt = rng.uniform(0.015, 0.022), fh = (H - tt - hb) / n;
    std::vector<Affine> where;
    for (int k = 0; k < n; ++k) where.push_back(at(0, hb + fh * (k + 0.5), 0.5 * D + 0.5 * dt));
    const auto f =
        b.add_copies("drawer_front", kFrontPath, make_box(Vec3(W, fh, dt)), where, pal.wood2);
    for (int k = 1; k < n; ++k)
        b.contact(f[static_cast<std::size_t>(k - 1)], f[static_cast<std::size_t>(k)]);
    // Nightstands on legs, and a third of the others, push to open, without handles (four legs,
    // two drawers with handles and their boxes would be 21 parts; the draw is made for
    // nightstands only).
    if (p.nightstand && (p.base_kind == 2 || rng.chance(1.0 / 3.0))) {
        b.feature("handle", "none");
    } else {
        bool knob = false;
        const io::Mesh handle = make_handle(rng, &knob);
        b.feature("handle", knob ? "knob" : "bar");
        const int per = (n <= 3 && W > 0.6) ? 2 : 1;
        std::vector<Affine> ha;
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < per; ++j) {
                const double x = per == 1 ? 0.0 : (j == 0 ? -0.25 * W : 0.25 * W);
                ha.push_back(at(x, hb + fh * (k + 0.5), 0.5 * D + dt));
            }
        const auto hd = b.add_copies("handle", kFrontPath, handle, ha, pal.metal);
        for (std::size_t i = 0; i < hd.size(); ++i)
            b.contact(hd[i], f[i / static_cast<std::size_t>(per)]);
    }
    for (int id : f) b.contact(c.sides, id);
    for (int k = 0; k < n; ++k)
        contact_covered_boards(b, c, p.tb, f[static_cast<std::size_t>(k)], hb + fh * k,
                               hb + fh * (k + 1));
    b.contact(f.back(), c.top);
    DrawerFronts fronts;
    for (int k = 0; k < n; ++k)
        fronts.add(f[static_cast<std::size_t>(k)], 0.0, hb + fh * k, hb + fh * (k + 1));
    fronts.width = W;
    return fronts;
}

/// TV-unit fronts: 2 to 4 doors or drawer fronts side by side (one copy group) from the base up
/// to the top face of the shelf, the open compartment above; a handle on each.
DrawerFronts add_tv_fronts(ShapeBuilder& b, const Palette& pal, Rng& rng, const StoragePlan& p,
                           const Carcass& c) {
    const double W = p.W, D = p.D, hb = p.hb;
    const int n = W < 1.3 ? 2 : W < 1.7 ? rng.integer(2, 3) : rng.integer(3, 4);
    const bool drawers = rng.chance(0.5);
    b.feature("tv_fronts", drawers ? "drawers" : "doors");
    const int shelf = c.boards[1];
    const double top = c.board_at[1].translation().y() + 0.5 * p.tb;
    const double dt = rng.uniform(0.015, 0.022), fw = W / n, fh = top - hb;
    std::vector<Affine> where;
    for (int k = 0; k < n; ++k)
        where.push_back(at(-0.5 * W + fw * (k + 0.5), hb + 0.5 * fh, 0.5 * D + 0.5 * dt));
    const auto f = b.add_copies(drawers ? "drawer_front" : "door", kFrontPath,
                                make_box(Vec3(fw, fh, dt)), where, pal.wood2);
    for (int k = 1; k < n; ++k)
        b.contact(f[static_cast<std::size_t>(k - 1)], f[static_cast<std::size_t>(k)]);
    b.contact(f.front(), c.sides[1]), b.contact(f.back(), c.sides[0]);
    for (int id : f) b.contact(id, c.bottom), b.contact(id, shelf);
    bool knob = false;
    const io::Mesh handle = make_handle(rng, &knob);
    b.feature("handle", knob ? "knob" : "bar");
    // Drawers: a handle centred near the top edge; doors: upright bars or knobs near the edge
    // that opens (towards the middle of the unit, mirrored about x = 0).
    const io::Mesh h =
        (drawers || knob) ? handle : transformed(handle, rot(Vec3::UnitZ(), 0.5 * kPi));
    std::vector<Affine> ha;
    for (int k = 0; k < n; ++k) {
        const double cx = -0.5 * W + fw * (k + 0.5);
        double x = cx;
        if (!drawers) {
            const double side = cx < -1e-9 ? 1.0 : cx > 1e-9 ? -1.0 : 0.0;
            x = cx + side * (0.5 * fw - 0.05);
        }
        ha.push_back(at(x, hb + fh * (drawers ? 0.75 : 0.6), 0.5 * D + dt));
    }
    const auto hd = b.add_copies("handle", kFrontPath, h, ha, pal.metal);
    for (std::size_t i = 0; i < hd.size(); ++i) b.contact(hd[i], f[i]);
    DrawerFronts fronts;
    if (drawers) {
        for (int k = 0; k < n; ++k)
            fronts.add(f[static_cast<std::size_t>(k)], -0.5 * W + fw * (k + 0.5), hb, top);
        fronts.width = fw;
    }
    return fronts;
}

/// Generator 1.6: the drawers behind `fronts` built as flat-pack drawers are, of their panels:
/// a bottom board, two sides standing on it against the back of the front, and a back between
/// the sides. Drawn for half the units with drawers, when the 20-part budget allows a box behind
/// every front (4 parts each) and the boxes fit; the others keep their fronts alone, as 1.5 made
/// them. The boxes run on runners that are not modelled: between the carcass's sides with a
/// clearance, clear of its boards and back panel, so they touch their fronts only.
void add_drawer_boxes(ShapeBuilder& b, const Palette& pal, Rng& rng, const StoragePlan& p,
                      const Carcass& c, const DrawerFronts& fronts) {
    if (fronts.ids.empty()) return;
    const auto n = fronts.ids.size();
    // Drawn first and only here, after every other draw of the shape, so that a unit that keeps
    // its fronts alone is 1.5's shape.
    const bool wanted = p.nightstand || rng.chance(0.5);
    if (!wanted || b.part_count() + 4 * static_cast<int>(n) > 20) {
        b.feature("drawer_build", "fronts");
        return;
    }
    const double g = rng.uniform(0.008, 0.015);    // runner clearance each side
    const double st = rng.uniform(0.012, 0.016);   // side and back thickness
    const double bt = rng.uniform(0.004, 0.008);   // bottom thickness
    const double gy = rng.uniform(0.008, 0.015);   // clearance above and below
    const double fill = rng.uniform(0.65, 0.85);   // box height / free height
    const double reach = rng.uniform(0.78, 0.92);  // box depth / free depth
    // Free height behind each front: its range less the boards that cut into it (the bottom
    // panel under the lowest, an inset top over the highest, a cabinet's shelf); every box is
    // one height, so that the boxes are copies.
    double free = 1e300;
    std::vector<double> base(n);
    for (std::size_t k = 0; k < n; ++k) {
        double lo = fronts.lo[k], hi = fronts.hi[k];
        for (std::size_t j = 0; j < c.boards.size(); ++j) {
            const double y = c.board_at[j].translation().y();
            const double b0 = y - 0.5 * p.tb, b1 = y + 0.5 * p.tb;
            if (b1 <= lo || b0 >= hi) continue;
            if (y < 0.5 * (fronts.lo[k] + fronts.hi[k]))
                lo = std::max(lo, b1);
            else
                hi = std::min(hi, b0);
        }
        base[k] = lo + gy;
        free = std::min(free, hi - lo - 2 * gy);
    }
    const double bw = fronts.width - 2 * p.t - 2 * g;  // inside the carcass sides
    const double hbox = fill * free, hs = hbox - bt;
    const double depth = p.D - (c.back >= 0 ? p.bt : 0.0) - 0.01;
    double L = reach * depth;
    // Deeper or shallower where a panel would pass for a copy of another part (a bottom as wide
    // and deep as the carcass's boards or as the front is wide and high, sides as long as the
    // back is wide); a unit where no depth will do keeps its fronts alone (wide units, whose
    // drawer backs are as long as their fronts and about as high).
    // The sizes of the bottom, a side and the back.
    auto panels = [&](double len) {
        return std::vector<Vec3>{Vec3(bw, bt, len), Vec3(st, hs, len), Vec3(bw - 2 * st, hs, st)};
    };
    auto alike = [&](const std::vector<Vec3>& m) {
        for (std::size_t i = 0; i < m.size(); ++i) {
            if (b.looks_like_a_part(m[i], 0.13)) return true;
            for (std::size_t j = 0; j < i; ++j)
                if (sizes_look_alike(m[i], m[j], 0.13)) return true;
        }
        return false;
    };
    // The drawn depth, else the nearest of 0.4 to 0.95 of the free depth in steps of 0.01 whose
    // panels pass for no other part.
    bool fits = !alike(panels(L));
    for (int k = 1; !fits && k <= 55; ++k)
        for (double r : {reach + 0.01 * k, reach - 0.01 * k})
            if (!fits && r >= 0.4 && r <= 0.95 && !alike(panels(r * depth)))
                L = r * depth, fits = true;
    if (hs < 0.05 || bw < 0.15 || !fits) {
        b.feature("drawer_build", "fronts");
        return;
    }
    b.feature("drawer_build", "panels");
    const std::vector<Vec3> m = panels(L);
    const double zf = 0.5 * p.D, zc = zf - 0.5 * L;  // the fronts' back faces lie at z = D / 2
    std::vector<Affine> bottoms, sides, backs;
    for (std::size_t k = 0; k < n; ++k) {
        const double x = fronts.x[k], y = base[k];
        bottoms.push_back(at(x, y + 0.5 * bt, zc));
        sides.push_back(at(x + 0.5 * bw - 0.5 * st, y + bt + 0.5 * hs, zc));
        sides.push_back(at(x - 0.5 * bw + 0.5 * st, y + bt + 0.5 * hs, zc));
        backs.push_back(at(x, y + bt + 0.5 * hs, zf - L + 0.5 * st));
    }
    const auto bo = b.add_copies("drawer_bottom", kDrawerPath, make_box(m[0]), bottoms, pal.wood);
    const auto si = b.add_copies("drawer_side", kDrawerPath, make_box(m[1]), sides, pal.wood);
    const auto ba = b.add_copies("drawer_back", kDrawerPath, make_box(m[2]), backs, pal.wood);
    for (std::size_t k = 0; k < n; ++k) {
        const int front = fronts.ids[k];
        b.contact(bo[k], front);
        for (std::size_t s = 2 * k; s < 2 * k + 2; ++s) {
            b.contact(si[s], front), b.contact(si[s], bo[k]), b.contact(si[s], ba[k]);
        }
        b.contact(ba[k], bo[k]);
    }
}

/// A lidded storage box: a bottom board between four walls standing on the floor (front and
/// back across the width, the sides between them), a lid cut like the bottom resting between the
/// walls at the top, a handle on the lid and on the side walls a handle each, a hand hole cut
/// through each (make_board_with_hole) or nothing.
void add_box(ShapeBuilder& b, const Palette& pal, Rng& rng) {
    const double W = rng.uniform(0.35, 0.9);
    const double D = keep_apart(rng.uniform(0.25, 0.55), W, 0.25, rng, -1);
    const double t = rng.uniform(0.01, 0.018);
    const double H = keep_apart(rng.uniform(0.2, 0.5), D - 2 * t, 0.25, rng);
    const int wood = rng.chance(0.5) ? pal.wood : pal.wood2;
    // Grips on the side walls: none, a handle each, or a hand hole cut through each wall.
    const int grips =
        pick_feature(b, rng, "grips", {0.35, 0.35, 0.3}, {"none", "handles", "hand_holes"});
    const auto fb =
        b.add_copies("wall", kBodyPath, make_box(Vec3(W, H, t)),
                     {at(0, 0.5 * H, 0.5 * D - 0.5 * t), at(0, 0.5 * H, -0.5 * D + 0.5 * t)}, wood);
    io::Mesh side = make_box(Vec3(t, H, D - 2 * t));
    if (grips == 2) {
        // A stadium 8-12 cm long and 2.5-3.5 cm high, its top 2-3.5 cm under the lid; the board
        // is built in the XY plane and turned to stand along Z.
        const double hl = std::min(rng.uniform(0.08, 0.12), 0.5 * (D - 2 * t));
        const double hh = rng.uniform(0.025, 0.035);
        const double yc = H - t - rng.uniform(0.02, 0.035) - 0.5 * hh;
        side = transformed(make_board_with_hole(Vec3(D - 2 * t, H, t), Vec2(hl, hh),
                                                Vec2(0.0, yc - 0.5 * H), segments(rng, 16, 32, 8)),
                           rot(Vec3::UnitY(), 0.5 * kPi));
    }
    const auto sides =
        b.add_copies("side_wall", kBodyPath, side,
                     {at(0.5 * W - 0.5 * t, 0.5 * H, 0), at(-0.5 * W + 0.5 * t, 0.5 * H, 0)}, wood);
    for (int s : sides) b.contact(fb, s);
    const auto boards = b.add_copies(std::vector<std::string>{"bottom_panel", "lid"}, kBodyPath,
                                     make_box(Vec3(W - 2 * t, t, D - 2 * t)),
                                     {at(0, 0.5 * t, 0), at(0, H - 0.5 * t, 0)}, wood);
    for (int id : boards) {
        b.contact(fb, id);
        b.contact(sides, id);
    }
    bool knob = false;
    const io::Mesh handle = make_handle(rng, &knob);
    b.feature("handle", knob ? "knob" : "bar");
    // One handle mesh: on the lid turned upwards, on the side walls turned outwards (one copy
    // group: different handles of about one size would look like copies to the geometry stage).
    std::vector<std::string> labels{"handle"};
    std::vector<Affine> where{at(0, H, 0) * rot(Vec3::UnitX(), -0.5 * kPi)};
    if (grips == 1) {
        const double y = H * rng.uniform(0.55, 0.75);
        labels.insert(labels.end(), {"side_handle", "side_handle"});
        where.push_back(at_rot_y(0.5 * W, y, 0, 0.5 * kPi));
        where.push_back(at_rot_y(-0.5 * W, y, 0, -0.5 * kPi));
    }
    const auto hd =
        grips == 1 ? b.add_copies(labels, kFrontPath, handle, where, pal.metal)
                   : std::vector<int>{b.add("handle", kFrontPath, handle, where[0], pal.metal)};
    b.contact(hd[0], boards[1]);
    if (grips == 1) b.contact(hd[1], sides[0]), b.contact(hd[2], sides[1]);
}

}  // namespace

SynthShape generate_storage(Rng& rng, int index) {
    ShapeBuilder b("storage");
    const Palette pal = make_palette(b, rng);
    const StoragePlan p = plan_storage(b, rng);
    if (p.box) {
        add_box(b, pal, rng);
        return b.finish(Category::storage, index);
    }
    const Carcass c = add_carcass(b, pal, rng, p);
    add_storage_base(b, pal, rng, p, c);
    DrawerFronts fronts;
    if (p.tv)
        fronts = add_tv_fronts(b, pal, rng, p, c);
    else if (p.kind == 1)
        fronts = add_doors(b, pal, rng, p, c);
    else if (p.kind == 2)
        fronts = add_drawer_fronts(b, pal, rng, p, c);
    add_drawer_boxes(b, pal, rng, p, c, fronts);
    return b.finish(Category::storage, index);
}

}  // namespace partasm::pipeline::synth
