#!/usr/bin/env python3
"""How well a synth data set covers the proportions of real furniture (docs/dataset.md
"Proportions against real furniture").

    scripts/synth-coverage.py BUILD/partasm SYNTH_DIR REAL_DATA... [--split train] [--threads 4]

Every shape, synthetic or real, becomes three numbers read off its bounding box in metres, Y up
(`partasm info --json`): log(height / width), log(depth / width) (width the larger of the two
horizontal extents) and log(largest extent). For each real shape of the split (REAL_DATA:
preprocessed data sets, e.g. the corpus and the default catalog; their manifests name each
shape's source) the Euclidean distance to the nearest synth shape of any category is taken;
the table gives per real category the median distance and the share of shapes farther than
0.06 (6 % in every ratio at once). Smaller is better covered.
"""
import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys

ap = argparse.ArgumentParser()
ap.add_argument("partasm")
ap.add_argument("synth")
ap.add_argument("real", nargs="+")
ap.add_argument("--split", default="train")
ap.add_argument("--threads", type=int, default=os.cpu_count() or 2)
a = ap.parse_args()


def box(path):
    r = subprocess.run([a.partasm, "-q", "info", "--json", path], capture_output=True, text=True)
    if r.returncode != 0:
        return None
    b = json.loads(r.stdout)["bounds"]
    w, h, d = (b["max"][i] - b["min"][i] for i in range(3))
    wide, deep = max(w, d), min(w, d)
    return (math.log(h / wide), math.log(deep / wide), math.log(max(wide, h)))


synth_manifest = json.load(open(os.path.join(a.synth, "manifest.json")))
synth_paths = [os.path.join(a.synth, s["file"]) for s in synth_manifest["shapes"]]
real = []
for d in a.real:
    for s in json.load(open(os.path.join(d, "manifest.json")))["shapes"]:
        if s["split"] == a.split:
            real.append((s["category"], s["source"]))

with concurrent.futures.ThreadPoolExecutor(a.threads) as ex:
    synth = [f for f in ex.map(box, synth_paths) if f]
    real_f = list(ex.map(lambda r: box(r[1]), real))

cats = ["chair", "table", "sofa", "bed", "storage", "lamp", "all"]
dist = {c: [] for c in cats}
for (cat, _), f in zip(real, real_f):
    if f is None:
        continue
    nn = min(math.dist(f, y) for y in synth)
    dist[cat].append(nn)
    dist["all"].append(nn)
print(f"{synth_manifest.get('generator', '?')}, {len(synth)} synth shapes; real {a.split} shapes "
      f"of {', '.join(os.path.basename(d.rstrip('/')) for d in a.real)}: median distance to the "
      "nearest synth shape / share beyond 0.06")
print("| " + " | ".join(cats) + " |")
print("|" + "---:|" * len(cats))
cells = []
for c in cats:
    v = sorted(dist[c])
    cells.append(f"{v[len(v) // 2]:.3f} / {100 * sum(x > 0.06 for x in v) / len(v):.0f} % ({len(v)})"
                 if v else "-")
print("| " + " | ".join(cells) + " |")
sys.stdout.flush()
