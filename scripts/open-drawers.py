#!/usr/bin/env python3
"""Pull the drawers of synth storage units out, to show the drawer boxes (docs/dataset.md).

    scripts/open-drawers.py SYNTH_DIR OUT_DIR [--pull 0.6] ID...

Reads SYNTH_DIR/manifest.json and SYNTH_DIR/<ID>.glb (as `partasm synth` writes them) and writes
OUT_DIR/<ID>.glb with every drawer moved forward (+Z) by PULL times its box's depth: the parts
labelled drawer_front, drawer_bottom, drawer_side and drawer_back, and the parts that touch a
drawer front (its handles). Standard library only; the GLB's binary chunk is copied unchanged,
only node matrices move.
"""
import argparse
import json
import os
import struct
import sys

DRAWER = ("drawer_front", "drawer_bottom", "drawer_side", "drawer_back")


def read_glb(path):
    data = open(path, "rb").read()
    magic, version, _ = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67 or version != 2:
        raise ValueError(f"{path}: not a glTF 2.0 binary")
    length, kind = struct.unpack_from("<II", data, 12)
    if kind != 0x4E4F534A:
        raise ValueError(f"{path}: first chunk is not JSON")
    return json.loads(data[20:20 + length]), data[20 + length:]


def write_glb(path, doc, rest):
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("synth_dir")
    ap.add_argument("out_dir")
    ap.add_argument("ids", nargs="+")
    ap.add_argument("--pull", type=float, default=0.6)
    a = ap.parse_args()
    manifest = os.path.join(a.synth_dir, "manifest.json")
    try:
        shapes = {s["id"]: s for s in json.load(open(manifest))["shapes"]}
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"open-drawers: {manifest}: not a synth manifest ({e})")
    for sid in a.ids:
        if sid not in shapes:
            sys.exit(f"open-drawers: {sid}: not in {manifest}")
    os.makedirs(a.out_dir, exist_ok=True)
    for sid in a.ids:
        s = shapes[sid]
        label = dict(zip(s["parts"], s["labels"]))
        fronts = {p for p in s["parts"] if label[p] == "drawer_front"}
        moving = {p for p in s["parts"] if label[p] in DRAWER}
        for x, y in s["contacts"]:
            if x in fronts and label[y] == "handle":
                moving.add(y)
            if y in fronts and label[x] == "handle":
                moving.add(x)
        try:
            doc, rest = read_glb(os.path.join(a.synth_dir, s["file"]))
        except (OSError, ValueError, struct.error) as e:
            sys.exit(f"open-drawers: {e}")
        # A box's depth, about: the spread of the drawer parts' z translations (the fronts to the
        # backs).
        zs = [n["matrix"][14] for n in doc["nodes"] if n.get("name") in moving and "matrix" in n]
        depth = max(zs) - min(zs) if len(zs) > 1 else 0.3
        for n in doc["nodes"]:
            if n.get("name") in moving and "matrix" in n:
                n["matrix"][14] += a.pull * depth
        write_glb(os.path.join(a.out_dir, s["file"]), doc, rest)


if __name__ == "__main__":
    main()
