#!/usr/bin/env python3
"""Markdown tables for docs/model-card.md from `partasm eval` reports (report.json).

    scripts/model-card-tables.py synth EVAL_DIR/report.json      # per category, every table
    scripts/model-card-tables.py ablation ABLATION_DIR/report.json
    scripts/model-card-tables.py symmetry EVAL_DIR/report.json   # CA among shapes with PA 100 %

SCD and SCD (DGL) are printed x 1e3, PA and CA in %.
"""
import json
import sys


def table(t, categories=None):
    rows = t["rows"]
    if categories:
        rows = [r for r in rows if r["name"] in categories]
    out = [f"**{t['title']}** — {t['note']}", "",
           "| | shapes | SCD x1e3 | SCD (DGL) x1e3 | PA % (pooled) | PA % (per shape) | CA % |",
           "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        out.append(f"| {r['name']} | {r['shapes']} | {1e3 * r['scd']:.2f} | {1e3 * r['scd_dgl']:.2f} | "
                   f"{100 * r['pa']:.1f} | {100 * r['pa_per_shape']:.1f} | {100 * r['ca']:.1f} |")
    return "\n".join(out) + "\n"


def main():
    kind, path = sys.argv[1], sys.argv[2]
    rep = json.load(open(path))
    if kind in ("synth", "ablation"):
        for t in rep["tables"]:
            print(table(t))
    elif kind == "symmetry":
        shapes = [s for s in rep["shapes"] if s["contacts"] > 0]
        perfect = [s for s in shapes if s["pa"] >= 1.0]
        mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")
        print(f"{len(perfect)} of {len(shapes)} test shapes with contacts have every part placed right "
              f"(PA 100 %, sample chosen by SCD); their mean CA is {100 * mean([s['ca'] for s in perfect]):.1f} % "
              f"(all shapes: {100 * mean([s['ca'] for s in shapes]):.1f} %).")
    else:
        sys.exit(f"unknown kind {kind}")


if __name__ == "__main__":
    main()
