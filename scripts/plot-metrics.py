#!/usr/bin/env python3
"""Learning curves of a `partasm train` run as a standalone SVG (no plotting library needed).

    scripts/plot-metrics.py RUN/metrics.jsonl OUT.svg

Left: training loss per step (thin) and its running mean over 25 steps (thick).
Right: validation PA and CA (%) per epoch.
"""
import json
import sys


def polyline(points, box, xr, yr, colour, width):
    x0, y0, w, h = box
    (xa, xb), (ya, yb) = xr, yr
    pts = []
    for x, y in points:
        px = x0 + (x - xa) / max(xb - xa, 1e-12) * w
        py = y0 + h - (y - ya) / max(yb - ya, 1e-12) * h
        pts.append(f"{px:.1f},{py:.1f}")
    return f'<polyline fill="none" stroke="{colour}" stroke-width="{width}" points="{" ".join(pts)}"/>'


def axes(box, xr, yr, xlabel, ylabel):
    x0, y0, w, h = box
    out = [f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#888"/>']
    out.append(f'<text x="{x0 + w / 2}" y="{y0 + h + 32}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="{x0 - 44}" y="{y0 + h / 2}" text-anchor="middle" '
               f'transform="rotate(-90 {x0 - 44} {y0 + h / 2})">{ylabel}</text>')
    for i in range(5):
        fx, fy = i / 4, i / 4
        out.append(f'<text x="{x0 + fx * w:.0f}" y="{y0 + h + 16}" text-anchor="middle" font-size="11">'
                   f'{xr[0] + fx * (xr[1] - xr[0]):.4g}</text>')
        out.append(f'<text x="{x0 - 6}" y="{y0 + h - fy * h + 4:.0f}" text-anchor="end" font-size="11">'
                   f'{yr[0] + fy * (yr[1] - yr[0]):.3g}</text>')
    return out


def main():
    rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    train = [(r["step"], r["loss"]) for r in rows if "loss" in r and "val_pa" not in r]
    val = [r for r in rows if "val_pa" in r]
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="960" height="360" font-family="sans-serif" '
           'font-size="13"><rect width="960" height="360" fill="white"/>']
    if train:
        box, xr = (70, 30, 380, 260), (train[0][0], train[-1][0])
        yr = (0, max(l for _, l in train))
        svg += axes(box, xr, yr, "step", "training loss")
        svg.append(polyline(train, box, xr, yr, "#9ecae1", 1))
        k, smooth = 25, []
        for i in range(len(train)):
            window = train[max(0, i - k + 1): i + 1]
            smooth.append((train[i][0], sum(l for _, l in window) / len(window)))
        svg.append(polyline(smooth, box, xr, yr, "#08519c", 2.5))
    if val:
        box = (560, 30, 380, 260)
        xr = (min(r["epoch"] for r in val), max(max(r["epoch"] for r in val), min(r["epoch"] for r in val) + 1))
        yr = (0, max(100.0 * max(max(r["val_pa"], r["val_ca"]) for r in val), 1.0))
        svg += axes(box, xr, yr, "epoch", "validation % (PA blue, CA orange)")
        svg.append(polyline([(r["epoch"], 100 * r["val_pa"]) for r in val], box, xr, yr, "#08519c", 2.5))
        svg.append(polyline([(r["epoch"], 100 * r["val_ca"]) for r in val], box, xr, yr, "#e6550d", 2.5))
    svg.append("</svg>")
    with open(sys.argv[2], "w") as f:
        f.write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
