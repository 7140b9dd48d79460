"""The pieces of partasm's network (model/train/networks.cpp) written in Python PyTorch, shared by the
side-by-side benchmarks bench/train_throughput.py and bench/inference_pytorch.py. Module names
are the ones of partasm's model files (net.pointnet.l1.weight, ...)."""
import torch
import torch.nn as nn
import torch.nn.functional as F


class PointNet(nn.Module):
    """Per-point MLP 3 -> 64 -> 128 -> 256 -> out_dim, max-pooled over the points."""

    def __init__(self, out_dim):
        super().__init__()
        self.l1, self.l2 = nn.Linear(3, 64), nn.Linear(64, 128)
        self.l3, self.l4 = nn.Linear(128, 256), nn.Linear(256, out_dim)

    def forward(self, x):
        x = F.relu(self.l1(x))
        x = F.relu(self.l2(x))
        x = F.relu(self.l3(x))
        return self.l4(x).max(-2)[0]


class Predictor(nn.Module):
    """Pose head: tanh translation, quaternion biased by [1, 0, 0, 0] and normalized."""

    def __init__(self, d):
        super().__init__()
        self.l1, self.l2, self.l3 = nn.Linear(d, 256), nn.Linear(256, 256), nn.Linear(256, 7)
        self.register_buffer("bias", torch.tensor([1.0, 0, 0, 0]), persistent=False)

    def forward(self, x):
        x = self.l3(F.relu(self.l2(F.relu(self.l1(x)))))
        t = torch.tanh(x[..., :3])
        q = x[..., 3:] + self.bias
        q = q / q.norm(dim=-1, keepdim=True).clamp_min(1e-8)
        return torch.cat([t, q], -1)
