#!/usr/bin/env python3
"""Inference throughput of a partasm model run in Python PyTorch eager (Debian python3-torch),
for the side-by-side figure of docs/benchmarks.md ("### Against Python PyTorch eager").
Run through bench/inference_vs_pytorch.sh, which runs partasm's engine (bench/inference_bench)
on the same model file and the same inputs in the same run.

The network is rebuilt from model.json and its weights are loaded from model.safetensors with
strict key checking (the file's tensor names are PyTorch's own module names), so it is the same
model, not a look-alike; before timing, the zero-noise poses are compared with the ones the
engine wrote (bench/inference_bench --dump DIR) and the largest difference is printed.

Usage: /usr/bin/python3 bench/inference_pytorch.py --model DIR --inputs DUMP_DIR
           [--threads 2] [--iters 10] [--batch-first 1]
--batch-first 1 (default) builds the encoder layers batch-first, which lets PyTorch 1.13 take its
fused "fast path" for TransformerEncoderLayer in inference; 0 is the reference code's
sequence-first layout (the plain path). Both compute the same function.
Prints one JSON line per batch size: {"impl": "pytorch-eager", "shapes_per_s": ..., ...}.
"""
import argparse
import json
import os
import struct
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from partasm_pytorch import PointNet, Predictor


class Transformer(nn.Module):
    """model/train/networks.cpp AssemblyTransformerImpl, same module names."""

    def __init__(self, a, batch_first):
        super().__init__()
        d, self.noise_dim, self.batch_first = a["d_model"], a["noise_dim"], batch_first
        self.max_parts, self.encoding = a["max_parts"], a["encoding"]
        enc_dim = {"none": 0, "inter": 1, "intra": 1, "both": 2}[self.encoding] * self.max_parts
        self.pointnet = PointNet(d)
        self.input_proj = nn.Linear(d + self.noise_dim, d)
        self.layer_proj = nn.ModuleList([nn.Linear(d + 7 + enc_dim, d) for _ in range(a["layers"])])
        self.layers = nn.ModuleList([
            nn.TransformerEncoderLayer(d, a["heads"], dim_feedforward=a["ff_dim"], dropout=0.0,
                                       batch_first=batch_first) for _ in range(a["layers"])])
        self.predictor = Predictor(d)

    def encode(self, equivalence):
        B, P = equivalence.shape
        parts = []
        if self.encoding in ("inter", "both"):
            parts.append(F.one_hot(torch.arange(P).clamp(max=self.max_parts - 1), self.max_parts).expand(B, P, -1))
        if self.encoding in ("intra", "both"):
            parts.append(F.one_hot(equivalence.long().clamp(0, self.max_parts - 1), self.max_parts))
        return torch.cat(parts, -1).float() if parts else torch.zeros(B, P, 0)

    def forward(self, points, encoding, noise):
        h = self.pointnet(points)
        if self.noise_dim:
            h = torch.cat([h, noise], -1)
        h = self.input_proj(h)
        B, P = h.shape[:2]
        pose = torch.zeros(B, P, 7)
        pose[..., 3] = 1
        for proj, layer in zip(self.layer_proj, self.layers):
            x = proj(torch.cat([h, pose, encoding], -1))
            # Every part is real here: no padding mask (as the engine, which has none to apply).
            h = layer(x) if self.batch_first else layer(x.transpose(0, 1)).transpose(0, 1)
            pose = self.predictor(h)
        return pose


def size_order(points, eq, k):
    """model/engine/part_order.cpp's "size" order of one shape's parts (P x n x 3 canonical points):
    decreasing sum, then largest, of the first k points' box extents, then class id, then index."""
    c = points[:, :k].numpy() if k > 0 else points.numpy()
    e = (c.max(1) - c.min(1)).astype(np.float32)
    total = (e[:, 0] + e[:, 1]) + e[:, 2]
    keys = [(-float(total[i]), -float(e[i].max()), int(eq[i]), i) for i in range(len(e))]
    return [key[3] for key in sorted(keys)]


def to_network_order(points, eq, arch):
    """The parts as the network sees them (ModelConfig::part_order) and each shape's order."""
    if arch.get("part_order", "dataset") != "size":
        return points, eq, None
    orders, pts, eqs = [], [], []
    for b in range(points.shape[0]):
        order = size_order(points[b], eq[b], arch.get("points", 0))
        renumber = {}
        eqs.append([int(eq[b][i]) if eq[b][i] < 0 else renumber.setdefault(int(eq[b][i]), len(renumber))
                    for i in order])
        pts.append(points[b][order])
        orders.append(order)
    return torch.stack(pts), torch.tensor(eqs, dtype=eq.dtype), orders


def read_safetensors(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        data = f.read()
    out = {}
    for name, v in header.items():
        if name == "__metadata__":
            continue
        assert v["dtype"] == "F32", (name, v["dtype"])
        b, e = v["data_offsets"]
        out[name] = torch.from_numpy(np.frombuffer(data[b:e], dtype="<f4").reshape(v["shape"]).copy())
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", required=True)
    ap.add_argument("--inputs", required=True)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--iters", type=int, default=10)
    ap.add_argument("--batch-first", type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    arch = json.load(open(os.path.join(a.model, "model.json")))["architecture"]
    assert arch["architecture"] == "transformer", "only the instance-encoded transformer"
    net = Transformer(arch, bool(a.batch_first)).eval()
    weights = {k[4:]: v for k, v in read_safetensors(os.path.join(a.model, "model.safetensors")).items()
               if k.startswith("net.")}
    net.load_state_dict(weights, strict=True)

    shape = json.load(open(os.path.join(a.inputs, "shape.json")))
    B, P, n = shape["batch"], shape["parts"], shape["points"]
    points = torch.from_numpy(np.fromfile(os.path.join(a.inputs, "points.f32"), "<f4").reshape(B, P, n, 3))
    eq = torch.from_numpy(np.fromfile(os.path.join(a.inputs, "equivalence.i32"), "<i4").reshape(B, P))
    expected = torch.from_numpy(np.fromfile(os.path.join(a.inputs, "poses.f32"), "<f4").reshape(B, P, 7))

    # The engine's poses are in the caller's part order; the network runs in its own (part_order).
    points, eq, orders = to_network_order(points, eq, arch)
    with torch.inference_mode():
        encoding = net.encode(eq)
        noise = torch.zeros(B, P, arch["noise_dim"])
        poses = net(points, encoding, noise)
        if orders is not None:
            back = torch.empty_like(poses)
            for b, order in enumerate(orders):
                back[b, order] = poses[b]
            poses = back
        diff = float((poses - expected).abs().max())
        for batch in (1, B):
            args = (points[:batch], encoding[:batch], noise[:batch])
            net(*args)  # warm-up
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(a.iters):
                net(*args)
            s, cpu = time.perf_counter() - t0, time.process_time() - c0
            print(json.dumps({"impl": "pytorch-eager", "torch": torch.__version__, "batch_first": bool(a.batch_first),
                              "batch": batch, "parts": P, "points": n, "layers": arch["layers"],
                              "d_model": arch["d_model"], "threads": a.threads,
                              "ms_per_call": 1000 * s / a.iters, "shapes_per_s": batch * a.iters / s,
                              "cpu_s_per_shape": cpu / (batch * a.iters), "max_abs_diff_vs_engine": diff}),
                  flush=True)


if __name__ == "__main__":
    main()
