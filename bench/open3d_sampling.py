#!/usr/bin/python3
"""Open3D's side of bench/sampling_vs_open3d.sh: the same work as sampling_bench on the same
part meshes (DIR/parts/NN.obj written by `sampling_bench --write-model DIR`).

Per part: sample_points_uniformly(points * oversampling) (area-weighted random points), then
farthest_point_down_sample(points), then get_oriented_bounding_box() as the part frame (the
reference's frame; partasm's equivalent stage is the CGAL principal-axes fit). Prints the
median of each figure over --repeat runs as one JSON object.

Usage: open3d_sampling.py DIR [--repeat R] [--points N] [--oversampling K]
"""
import argparse
import glob
import json
import os
import statistics
import time

import open3d as o3d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--oversampling", type=int, default=8)
    a = ap.parse_args()
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    files = sorted(glob.glob(os.path.join(a.dir, "parts", "*.obj")))
    if not files:
        raise SystemExit(f"open3d_sampling.py: no parts in {a.dir}/parts")
    meshes = [o3d.io.read_triangle_mesh(f) for f in files]
    triangles = sum(len(m.triangles) for m in meshes)

    def once():
        t_sample = t_fps = t_frames = 0.0
        t0 = time.perf_counter()
        for m in meshes:
            s = time.perf_counter()
            pcd = m.sample_points_uniformly(number_of_points=a.points * a.oversampling)
            f = time.perf_counter()
            down = pcd.farthest_point_down_sample(a.points)
            g = time.perf_counter()
            m.get_oriented_bounding_box()
            h = time.perf_counter()
            assert len(down.points) == a.points
            t_sample += f - s
            t_fps += g - f
            t_frames += h - g
        return time.perf_counter() - t0, t_sample, t_fps, t_frames

    once()  # warm-up, as sampling_bench does
    runs = [once() for _ in range(a.repeat)]
    med = [statistics.median(r[k] for r in runs) for k in range(4)]
    print(json.dumps({
        "tool": f"open3d {o3d.__version__}",
        "parts": len(meshes),
        "triangles": triangles,
        "points_per_part": a.points,
        "candidates_per_part": a.points * a.oversampling,
        "repeat": a.repeat,
        "wall_end_to_end_s": med[0],
        "sum_sample_points_uniformly_s": med[1],
        "sum_fps_s": med[2],
        "sum_oriented_bounding_box_s": med[3],
    }))


if __name__ == "__main__":
    main()
