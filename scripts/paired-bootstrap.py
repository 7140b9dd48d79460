#!/usr/bin/env python3
"""The PA difference of two evaluations of the same shapes, with a paired bootstrap interval.

    scripts/paired-bootstrap.py A.json B.json [--resamples 2000] [--seed 1] [--category C]

A.json and B.json are `partasm eval ... --json` outputs (or report.json files of `--report`) over
the same data split. Each shape's entry is the Min-of-N sample chosen by SCD (docs/evaluation.md),
so with `--samples 10` this compares one sample per shape, not the best-per-metric table rows.
Prints B - A of the per-shape PA (mean over shapes) and of the pooled PA (parts right over parts,
from each shape's `pa` times its part count), each with a 95 % percentile interval from resampling
the shapes with replacement (both runs resampled together: paired). Deterministic for a seed.
Shapes present in one file only are an error: the runs must cover the same shapes.
"""
import argparse
import json
import random
import sys


def load(path, category):
    try:
        with open(path) as f:
            shapes = json.load(f)["shapes"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"paired-bootstrap: {path}: {e}")
    return {s["shape_id"]: (s["pa"], s["parts"]) for s in shapes
            if category is None or s["category"] == category}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--resamples", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--category", default=None, help="only the shapes of this category")
    args = ap.parse_args()
    a, b = load(args.a, args.category), load(args.b, args.category)
    if set(a) != set(b):
        only = sorted(set(a) ^ set(b))
        sys.exit(f"paired-bootstrap: {args.a} and {args.b} cover different shapes ({len(only)} "
                 f"in one only, e.g. {only[0]})")
    if not a:
        sys.exit("paired-bootstrap: no shapes")
    ids = sorted(a)
    # Per shape: (PA difference, right parts in A, right parts in B, parts).
    rows = [(b[i][0] - a[i][0], a[i][0] * a[i][1], b[i][0] * b[i][1], a[i][1]) for i in ids]

    def stats(sample):
        n = len(sample)
        per_shape = sum(r[0] for r in sample) / n
        parts = sum(r[3] for r in sample)
        pooled = (sum(r[2] for r in sample) - sum(r[1] for r in sample)) / parts
        return per_shape, pooled

    rng = random.Random(args.seed)
    draws = [stats([rows[rng.randrange(len(rows))] for _ in rows]) for _ in range(args.resamples)]
    lo, hi = int(0.025 * args.resamples), int(0.975 * args.resamples) - 1
    point = stats(rows)
    for k, name in enumerate(["per shape", "pooled"]):
        v = sorted(d[k] for d in draws)
        print(f"{name}: B - A = {100 * point[k]:+.1f} PA points, 95 % interval "
              f"[{100 * v[lo]:+.1f}, {100 * v[hi]:+.1f}] ({len(rows)} shapes, "
              f"{args.resamples} resamples)")


if __name__ == "__main__":
    main()
