#!/usr/bin/env python3
"""How well a synth data set covers the proportions of real furniture (docs/dataset.md
"Proportions against real furniture").

    scripts/synth-coverage.py BUILD/partasm SYNTH_DIR REAL_DATA... [--split train] [--threads 4]

Every shape, synthetic or real, becomes three numbers read off its bounding box in metres, Y up
(`partasm info --json`; a furniture-library entry's catalog size, which its placement gives it): log(height / width), log(depth / width) (width the larger of the two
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


def features(w, h, d):
    wide, deep = max(w, d), min(w, d)
    return (math.log(h / wide), math.log(deep / wide), math.log(max(wide, h)))


def info(path):
    r = subprocess.run([a.partasm, "-q", "info", "--json", path], capture_output=True, text=True)
    return json.loads(r.stdout) if r.returncode == 0 else None


def box(path):
    j = info(path)
    if j is None:
        return None
    b = j["bounds"]
    return features(*(b["max"][i] - b["min"][i] for i in range(3)))


# A furniture library's entries ("LIB.sh3f#N") are placed at their catalog sizes, which one
# `info LIB` lists for every entry: one read of each library instead of one per entry.
library_sizes = {}


def library_box(address):
    lib, n = address.rsplit("#", 1)
    if lib not in library_sizes:
        j = info(lib)
        library_sizes[lib] = {e["index"]: e for e in (j or {}).get("entries", [])}
    e = library_sizes[lib].get(int(n))
    return features(e["width_m"], e["height_m"], e["depth_m"]) if e else None


synth_manifest = json.load(open(os.path.join(a.synth, "manifest.json")))
synth_paths = [os.path.join(a.synth, s["file"]) for s in synth_manifest["shapes"]]
real = []
for d in a.real:
    for s in json.load(open(os.path.join(d, "manifest.json")))["shapes"]:
        if s["split"] == a.split:
            real.append((s["category"], s["source"]))

with concurrent.futures.ThreadPoolExecutor(a.threads) as ex:
    synth = [f for f in ex.map(box, synth_paths) if f]
    real_f = list(ex.map(lambda r: None if "#" in r[1] else box(r[1]), real))
real_f = [library_box(r[1]) if "#" in r[1] else f for r, f in zip(real, real_f)]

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
