#!/usr/bin/env python3
"""Box-furniture probes: does a model assemble furniture whose parts are plain boxes?

Writes N OBJ files (one object per part, Y up, floor at y = 0) of three designs every furniture
catalogue has and synth makes too, cut as simply as they come:
  table  a top on four legs at its corners;
  chair  a seat on four legs and a back board standing on the seat's rear edge (lower than
         the seat is wide, so the two boards are not one equivalence class);
  shelf  two sides, a bottom, a top and 0-3 shelves between them, with no back panel (every synth
         storage unit has one) unless --back is given.
Two proportion sets: `thin` (synth's own ranges: legs 3-8 % of the width, boards 1.5-5 %) and
`chunky` (game assets and toy kits: legs and boards up to 22 %). Not training data: a probe of
what the network relies on (docs/model-card.md, "Sub-assemblies and part proportions").

Usage: scripts/box-probe.py OUT_DIR [--count 60] [--seed 11] [--proportions thin|chunky] [--back]
Then: partasm preprocess OUT_DIR --out-dir DATA --seed 7
      partasm eval --model M --data DATA --data-split all --samples 1 --seed 7 --no-inprocess \
          --json > EVAL.json
      scripts/box-probe.py --score EVAL.json     (PA % per shape, averaged per design)
"""
import argparse
import collections
import json
import os
import random


def box(cx, y0, cz, sx, sy, sz):
    return ((cx - sx / 2, y0, cz - sz / 2), (cx + sx / 2, y0 + sy, cz + sz / 2))


def write_obj(path, boxes):
    lines, first = [], 1
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    for name, (lo, hi) in boxes:
        lines.append(f"o {name}")
        for i in range(8):
            c = [(lo, hi)[(i >> a) & 1][a] for a in range(3)]
            lines.append("v {:.5f} {:.5f} {:.5f}".format(*c))
        lines += ["f " + " ".join(str(first + k) for k in f) for f in faces]
        first += 8
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def legs(w, d, t, h, inset):
    lx, lz = w / 2 - inset - t / 2, d / 2 - inset - t / 2
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
    return [(f"leg{i}", box(sx * lx, 0, sz * lz, t, h, t)) for i, (sx, sz) in enumerate(corners)]


def table(u, thin):
    w, d, h = 1.0, u(0.5, 1.0), u(0.35, 0.9)
    top, leg = (u(0.02, 0.05), u(0.03, 0.07)) if thin else (u(0.02, 0.2), u(0.04, 0.22))
    return [("top", box(0, h, 0, w, top, d))] + legs(w, d, leg, h, u(0, 0.1))


def chair(u, thin):
    s, h, inset, back_h = 1.0, u(0.6, 1.1), u(0, 0.08), u(0.4, 0.85)
    seat, leg, back = ((u(0.03, 0.08), u(0.04, 0.08), u(0.03, 0.06)) if thin else
                       (u(0.05, 0.2), u(0.06, 0.22), u(0.05, 0.2)))
    parts = [("seat", box(0, h, 0, s, seat, s))] + legs(s, s, leg, h, inset)
    return parts + [("back", box(0, h + seat, -s / 2 + back / 2, s, back_h, back))]


def shelf(u, thin, rng, with_back):
    w, h, d = 1.0, u(0.5, 2.5), u(0.25, 0.6)
    t = u(0.015, 0.04) if thin else u(0.03, 0.12)
    parts = [("side0", box(-w / 2 + t / 2, 0, 0, t, h, d)), ("side1", box(w / 2 - t / 2, 0, 0, t, h, d)),
             ("bottom", box(0, 0, 0, w - 2 * t, t, d)), ("top", box(0, h - t, 0, w - 2 * t, t, d))]
    k = rng.randint(0, 3)
    parts += [(f"shelf{i}", box(0, (h - t) * (i + 1) / (k + 1), 0, w - 2 * t, t, d)) for i in range(k)]
    if with_back:
        parts.append(("back", box(0, 0, -d / 2 - 0.005, w, h, 0.01)))
    return parts


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir", nargs="?")
    ap.add_argument("--score", metavar="EVAL_JSON",
                    help="print PA %% per shape averaged per design from `partasm eval --json`")
    ap.add_argument("--count", type=int, default=60, help="shapes, the designs in turn [60]")
    ap.add_argument("--seed", type=int, default=11, help="random seed [11]")
    ap.add_argument("--proportions", choices=["thin", "chunky"], default="chunky")
    ap.add_argument("--back", action="store_true", help="give the shelving units a back panel")
    a = ap.parse_args()
    if a.score:
        with open(a.score) as f:
            shapes = json.load(f)["shapes"]
        by = collections.defaultdict(list)
        for sh in shapes:
            by[sh["shape_id"].split("_")[0]].append(sh["pa"])
        cells = [f"{k} {100 * sum(v) / len(v):.1f}" for k, v in sorted(by.items())]
        allv = [x for v in by.values() for x in v]
        print(" ".join(cells + [f"all {100 * sum(allv) / max(1, len(allv)):.1f}"]))
        return
    if not a.out_dir:
        ap.error("OUT_DIR is required (or --score)")
    rng = random.Random(a.seed)
    thin = a.proportions == "thin"
    os.makedirs(a.out_dir, exist_ok=True)
    for i in range(a.count):
        kind = ("table", "chair", "shelf")[i % 3]
        parts = (table(rng.uniform, thin) if kind == "table" else chair(rng.uniform, thin)
                 if kind == "chair" else shelf(rng.uniform, thin, rng, a.back))
        write_obj(os.path.join(a.out_dir, f"{kind}_{i:03d}.obj"), parts)


if __name__ == "__main__":
    main()
