#!/usr/bin/env python3
"""Training throughput of the instance-encoded transformer written in Python PyTorch: the same
architecture, losses and batch as partasm's C++ trainer (model/), for the side-by-side figure in
docs/benchmarks.md ("## Training"). Run through scripts/bench-train.sh, which also runs the C++
side (bench/train_bench.cpp) with the same settings.

Usage: python3 bench/train_throughput.py --threads 2 --batch 8 --parts 10 --points 256 \
           --layers 6 --d-model 256 --samples 5 --steps 5 --warmup 1
Prints one JSON line: {"impl": "python", "shapes_per_s": ..., ...}.
"""
import argparse
import json
import math
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

from partasm_pytorch import PointNet, Predictor


# ---- network (model/train/networks.cpp; PointNet and Predictor shared in bench/partasm_pytorch.py) ----
class Transformer(nn.Module):
    def __init__(self, layers, d, heads, ff, noise_dim, enc_dim):
        super().__init__()
        self.pointnet = PointNet(d)
        self.input_proj = nn.Linear(d + noise_dim, d)
        self.layer_proj = nn.ModuleList([nn.Linear(d + 7 + enc_dim, d) for _ in range(layers)])
        self.layers = nn.ModuleList(
            [nn.TransformerEncoderLayer(d, heads, dim_feedforward=ff, dropout=0.0) for _ in range(layers)])
        self.predictor = Predictor(d)

    def forward(self, points, mask, encoding, noise, samples):
        h = self.pointnet(points).repeat(samples, 1, 1)
        h = self.input_proj(torch.cat([h, noise], -1))
        SB, P = h.shape[0], h.shape[1]
        pose = torch.zeros(SB, P, 7)
        pose[..., 3] = 1
        padding = (~mask).repeat(samples, 1)
        enc = encoding.repeat(samples, 1, 1)
        out = []
        for proj, layer in zip(self.layer_proj, self.layers):
            x = proj(torch.cat([h, pose, enc], -1))
            h = layer(x.transpose(0, 1), src_key_padding_mask=padding).transpose(0, 1)
            pose = self.predictor(h)
            out.append(pose)
        return out


# ---- losses (model/train/losses.cpp) -----------------------------------------------------------------
def rotate(q, p):
    w, u = q[..., :1].unsqueeze(-2), q[..., 1:].unsqueeze(-2)
    uv = torch.cross(u.expand_as(p), p, dim=-1)
    return p + 2 * w * uv + 2 * torch.cross(u.expand_as(p), uv, dim=-1)


def transform(pose, p):
    return rotate(pose[..., 3:], p) + pose[..., :3].unsqueeze(-2)


def nearest(a, b, b_valid=None):
    with torch.no_grad():
        d = torch.baddbmm((a * a).sum(-1, keepdim=True) + (b * b).sum(-1).unsqueeze(1), a, b.transpose(1, 2),
                          beta=1.0, alpha=-2.0)
        if b_valid is not None:
            d.masked_fill_(~b_valid.unsqueeze(1), float("inf"))
        return d.argmin(-1)


def masked_mean(v, valid):
    if valid is None:
        return v.mean(-1)
    w = valid.float()
    return (v * w).sum(-1) / w.sum(-1).clamp_min(1)


def chamfer(a, b, av=None, bv=None):
    ab, ba = nearest(a, b, bv), nearest(b, a, av)
    nb = b.gather(1, ab.unsqueeze(-1).expand(-1, -1, 3))
    na = a.gather(1, ba.unsqueeze(-1).expand(-1, -1, 3))
    return masked_mean((a - nb).square().sum(-1), av) + masked_mean((b - na).square().sum(-1), bv)


def hungarian(cost):
    n = len(cost)
    inf = float("inf")
    u, v, p, way = [0.0] * (n + 1), [0.0] * (n + 1), [0] * (n + 1), [0] * (n + 1)
    for i in range(1, n + 1):
        p[0], j0 = i, 0
        minv, used = [inf] * (n + 1), [False] * (n + 1)
        while True:
            used[j0] = True
            i0, delta, j1 = p[j0], inf, 0
            for j in range(1, n + 1):
                if not used[j]:
                    cur = cost[i0 - 1][j - 1] - u[i0] - v[j]
                    if cur < minv[j]:
                        minv[j], way[j] = cur, j0
                    if minv[j] < delta:
                        delta, j1 = minv[j], j
            for j in range(n + 1):
                if used[j]:
                    u[p[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if p[j0] == 0:
                break
        while True:
            j1 = way[j0]
            p[j0] = p[j1]
            j0 = j1
            if j0 == 0:
                break
    a = [0] * n
    for j in range(1, n + 1):
        if p[j]:
            a[p[j] - 1] = j - 1
    return a


def match(pred, gt, points, eq, mask, k=100):
    with torch.no_grad():
        B, P = pred.shape[:2]
        perm = torch.arange(P).repeat(B, 1)
        groups, rows, pi, pj = [], [], [], []
        for b in range(B):
            classes = {}
            for i in range(P):
                if mask[b, i] and eq[b, i] >= 0:
                    classes.setdefault(int(eq[b, i]), []).append(i)
            for members in classes.values():
                if len(members) < 2:
                    continue
                for i in members:
                    for j in members:
                        rows.append(b), pi.append(i), pj.append(j)
                groups.append((b, members))
        if not groups:
            return perm
        r, pi, pj = torch.tensor(rows), torch.tensor(pi), torch.tensor(pj)
        pts = points[:, :, :k]
        cost = chamfer(transform(pred[r, pi], pts[r, pi]), transform(gt[r, pj], pts[r, pj])).double().tolist()
        off = 0
        for b, m in groups:
            n = len(m)
            c = [cost[off + i * n: off + (i + 1) * n] for i in range(n)]
            off += n * n
            a = hungarian(c)
            for i in range(n):
                perm[b, m[i]] = m[a[i]]
        return perm


def pose_losses(pred, gt, points, mask, shape_points):
    B, P, n = points.shape[:3]
    t = masked_mean((pred[..., :3] - gt[..., :3]).square().sum(-1), mask)
    rows = mask.reshape(-1).nonzero().squeeze(1)
    fp = points.reshape(B * P, n, 3)[rows]
    rp = rotate(pred.reshape(B * P, 7)[rows][:, 3:], fp)
    rg = rotate(gt.reshape(B * P, 7)[rows][:, 3:], fp)
    per = torch.zeros(B * P).index_add(0, rows, chamfer(rp, rg)).reshape(B, P)
    r = masked_mean(per, mask)
    k = min(shape_points, n) if shape_points > 0 else n
    sp = transform(pred, points[:, :, :k]).reshape(B, P * k, 3)
    sg = transform(gt, points[:, :, :k]).reshape(B, P * k, 3)
    valid = mask.unsqueeze(-1).expand(B, P, k).reshape(B, P * k)
    s = chamfer(sp, sg, valid, valid)
    return t + 10 * r + s


def objective(layers, points, poses, eq, mask, samples, shape_points):
    total = 0
    for pred in layers:
        perm = match(pred, poses, points, eq, mask)
        gt = poses.gather(1, perm.unsqueeze(-1).expand(-1, -1, 7))
        total = total + pose_losses(pred, gt, points, mask, shape_points)
    B = points.shape[0] // samples
    return total.reshape(samples, B).min(0)[0].mean()


def make_batch(B, P, n, seed):
    g = torch.Generator().manual_seed(seed)
    points = torch.rand(B, P, n, 3, generator=g) - 0.5
    poses = torch.cat([torch.rand(B, P, 3, generator=g) - 0.5, F.normalize(torch.randn(B, P, 4, generator=g), dim=-1)], -1)
    eq = torch.arange(P).repeat(B, 1)
    eq[:, 1] = 0  # parts 0 and 1 equivalent (one matched class per shape)
    eq[:, 3] = 2
    mask = torch.ones(B, P, dtype=torch.bool)
    mask[B // 2:, P - 2:] = False  # half the shapes have two padded slots
    eq[~mask] = -1
    return points, poses, eq, mask


def main():
    ap = argparse.ArgumentParser()
    for k, v in [("threads", 2), ("batch", 8), ("parts", 10), ("points", 256), ("layers", 6), ("d-model", 256),
                 ("heads", 8), ("ff-dim", 512), ("noise-dim", 64), ("max-parts", 20), ("samples", 5),
                 ("shape-points", 0), ("steps", 5), ("warmup", 1)]:
        ap.add_argument("--" + k, type=int, default=v)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    enc_dim = 2 * a.max_parts
    net = Transformer(a.layers, a.d_model, a.heads, a.ff_dim, a.noise_dim, enc_dim)
    opt = torch.optim.AdamW(net.parameters(), lr=1.5e-4, weight_decay=1e-4)
    points, poses, eq, mask = make_batch(a.batch, a.parts, a.points, 1)
    slots = torch.arange(a.parts).repeat(a.batch, 1)
    encoding = torch.cat([F.one_hot(slots, a.max_parts), F.one_hot(eq.clamp(0), a.max_parts)], -1).float()
    encoding = encoding * mask.unsqueeze(-1)
    S = a.samples
    rp, rg, re, rm = (points.repeat(S, 1, 1, 1), poses.repeat(S, 1, 1), eq.repeat(S, 1), mask.repeat(S, 1))
    times, cpu = [], []
    for step in range(a.warmup + a.steps):
        t0, c0 = time.perf_counter(), time.process_time()
        noise = torch.randn(S * a.batch, a.parts, a.noise_dim)
        opt.zero_grad()
        loss = objective(net(points, mask, encoding, noise, S), rp, rg, re, rm, S, a.shape_points)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
        opt.step()
        if step >= a.warmup:
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
    mean = sum(times) / len(times)
    cpu_mean = sum(cpu) / len(cpu)
    print(json.dumps({"impl": "python", "torch": torch.__version__, "threads": a.threads, "batch": a.batch,
                      "parts": a.parts, "points": a.points, "layers": a.layers, "d_model": a.d_model,
                      "samples": S, "shape_points": a.shape_points, "step_s": mean, "shapes_per_s": a.batch / mean,
                      "cpu_s_per_step": cpu_mean, "shapes_per_cpu_s": a.batch / cpu_mean, "loss": float(loss)}))


if __name__ == "__main__":
    main()
