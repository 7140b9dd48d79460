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

    with torch.inference_mode():
        encoding = net.encode(eq)
        noise = torch.zeros(B, P, arch["noise_dim"])
        diff = float((net(points, encoding, noise) - expected).abs().max())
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
