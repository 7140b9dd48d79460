#!/usr/bin/env python3
"""The physical scores of evaluated assemblies, one row per candidates file.

    scripts/candidate-scores.py [--sample K] A.jsonl [B.jsonl ...]

Each file is what `partasm eval ... --candidates FILE` writes (docs/evaluation.md): per shape and
sample, the metrics against the truth beside the ground-truth-free scores of
pipeline/assembly/score.h. For sample K of every shape (0 by default: the zero-noise one, what
`assemble` keeps without --samples), prints the mean over shapes of: the part accuracy (PA per
shape, %), the interpenetrating pairs, the contact graph's components, the mean and the largest
gap between parts and the deepest penetration (normalized units, x 1000), the mirror asymmetry
(x 1000), and the share of shapes with no interpenetrating pair and one component. Files must
cover the same shapes (the same data split, with and without a refinement, say); the rows after
the first also give the difference of each mean from the first file's.
"""
import argparse
import json
import sys

COLUMNS = [  # (header, key, scale)
    ("PA %", "pa", 100.0),
    ("pen. pairs", "penetrating_pairs", 1.0),
    ("components", "components", 1.0),
    ("mean gap", "mean_gap", 1000.0),
    ("max gap", "max_gap", 1000.0),
    ("deepest", "max_penetration", 1000.0),
    ("asym.", "asymmetry", 1000.0),
    ("sound %", "sound", 100.0),
]


def load(path, sample):
    rows = {}
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                if not line.strip():
                    continue
                j = json.loads(line)
                samples = j["samples"]
                if sample >= len(samples):
                    sys.exit(f"candidate-scores: {path}:{n}: no sample {sample} "
                             f"({len(samples)} given)")
                s = dict(samples[sample])
                for key in ("mean_gap", "max_gap", "max_penetration"):
                    if key not in s:
                        sys.exit(f"candidate-scores: {path}:{n}: no '{key}' (a candidates file "
                                 "written before the gaps were scored)")
                s["pa"] = s["parts_correct"] / max(1, j["parts"])
                s["sound"] = float(s["penetrating_pairs"] == 0 and s["components"] == 1)
                rows[j["shape_id"]] = s
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"candidate-scores: {path}: {e}")
    if not rows:
        sys.exit(f"candidate-scores: {path}: no shapes")
    return rows


def means(rows):
    return [sum(r[key] for r in rows.values()) * scale / len(rows) for _, key, scale in COLUMNS]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--sample", type=int, default=0)
    a = ap.parse_args()
    runs = [(f, load(f, a.sample)) for f in a.files]
    first = runs[0][1]
    for f, rows in runs[1:]:
        if rows.keys() != first.keys():
            sys.exit(f"candidate-scores: {f} and {runs[0][0]} cover different shapes")
    print(f"{len(first)} shapes, sample {a.sample}; gaps, depth and asymmetry x 1000 "
          "(normalized units)")
    width = max(len(f) for f, _ in runs)
    print(f"{'file':<{width}}  " + "  ".join(f"{h:>11}" for h, _, _ in COLUMNS))
    base = means(first)
    for k, (f, rows) in enumerate(runs):
        m = means(rows)
        cells = [f"{v:11.2f}" if k == 0 else f"{v:6.2f} {v - b:+.2f}".rjust(11)
                 for v, b in zip(m, base)]
        print(f"{f:<{width}}  " + "  ".join(cells))


if __name__ == "__main__":
    main()
