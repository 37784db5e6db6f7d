#!/usr/bin/python3
"""PyTorch reference of the DeepGesture/DSG denoiser (SPEC §1), written from the specification.

It is the other side of the C++ parity tests: it reads a checkpoint (SPEC §8) and a dg-forward
input file, runs the model in eval mode and writes what dg-forward writes (x0_hat, and with
--grad the loss and grad/<dotted name>), optionally the losses of a few AdamW steps.

Usage: denoiser_ref.py --checkpoint CK.h5 --input IN.h5 --output OUT.h5 [--grad]
                       [--adamw-steps K --lr LR --weight-decay WD]
Exit code 3 means torch is not importable (callers skip).
"""
import argparse
import json
import math
import sys

try:
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
except ImportError:
    print("torch is not importable", file=sys.stderr)
    sys.exit(3)
import h5py
import numpy as np


def sinusoidal_table(rows, width):
    """pe[p, 2i] = sin(p w_i), pe[p, 2i+1] = cos(p w_i), w_i = exp(-ln(10000) 2i / width); float64."""
    p = np.arange(rows, dtype=np.float64)[:, None]
    w = np.exp(-math.log(10000.0) * np.arange(0, width, 2, dtype=np.float64) / width)[None, :]
    pe = np.zeros((rows, width))
    pe[:, 0::2] = np.sin(p * w)
    pe[:, 1::2] = np.cos(p * w)
    return torch.from_numpy(pe.astype(np.float32))


def rotary(x, heads, pos0):
    """NeoX half-split rotary per head of x (B, L, C), positions pos0.. (angles in float64)."""
    B, L, C = x.shape
    hd = C // heads
    half = hd // 2
    pos = np.arange(pos0, pos0 + L, dtype=np.float64)[:, None]
    inv = 10000.0 ** (-2.0 * np.arange(half, dtype=np.float64) / hd)[None, :]
    f = pos * inv
    cos = torch.from_numpy(np.cos(f).astype(np.float32))  # (L, hd/2)
    sin = torch.from_numpy(np.sin(f).astype(np.float32))
    u = x.reshape(B, L, heads, hd)
    u1, u2 = u[..., :half], u[..., half:]
    c, s = cos[None, :, None, :], sin[None, :, None, :]
    return torch.cat([u1 * c - u2 * s, u2 * c + u1 * s], dim=-1).reshape(B, L, C)


def local_attention(u, heads, window, p, training):
    """q = k = v = u (B, M, C); causal, window, one window of look-back; -FLT_MAX masking."""
    B, M, C = u.shape
    hd = C // heads
    if M % window != 0:
        raise ValueError("M must be a multiple of the window")
    h = u.reshape(B, M, heads, hd).permute(0, 2, 1, 3)  # (B, H, M, hd)
    i = torch.arange(M)[:, None]
    j = torch.arange(M)[None, :]
    allowed = (j <= i) & (torch.div(j, window, rounding_mode="floor") >= torch.div(i, window, rounding_mode="floor") - 1)
    mask = torch.zeros(M, M)
    mask[~allowed] = -torch.finfo(torch.float32).max
    scores = h @ h.transpose(-1, -2) / math.sqrt(hd) + mask
    prob = F.dropout(torch.softmax(scores, dim=-1), p, training)
    return (prob @ h).permute(0, 2, 1, 3).reshape(B, M, C)


class Holder(nn.Module):
    """A named container, to reproduce DSG's dotted parameter names."""


class TimestepEmbedder(nn.Module):
    def __init__(self, width, rows):
        super().__init__()
        self.register_buffer("pe", sinusoidal_table(rows, width), persistent=False)
        self.time_embed = nn.Sequential(nn.Linear(width, width), nn.SiLU(), nn.Linear(width, width))

    def forward(self, t):
        return self.time_embed(self.pe[t])


class Denoiser(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        C = cfg["latent_dim"]
        self.embed_timestep = TimestepEmbedder(C, cfg["max_timesteps"])
        self.embed_style = nn.Linear(len(cfg["styles"]), cfg["style_latent"])
        self.embed_text = nn.Linear(cfg["n_seed"] * cfg["motion_dim"], C - cfg["style_latent"])
        self.WavEncoder = Holder()
        self.WavEncoder.audio_feature_map = nn.Linear(cfg["audio_dim"], cfg["audio_latent"])
        if cfg["text_dim"] > 0:
            self.text_linear_encoder = Holder()
            self.text_linear_encoder.text_feature_map = nn.Linear(cfg["text_dim"], cfg["audio_latent"])
        self.input_process = Holder()
        self.input_process.poseEmbedding = nn.Linear(cfg["motion_dim"], C)
        self.input_process2 = nn.Linear(2 * C + cfg["audio_latent"], C)
        layer = nn.TransformerEncoderLayer(C, cfg["heads"], cfg["ff_size"], cfg["dropout"], activation="gelu",
                                           batch_first=True)
        self.seqTransEncoder = nn.TransformerEncoder(layer, cfg["layers"], enable_nested_tensor=False)
        self.output_process = Holder()
        self.output_process.poseFinal = nn.Linear(C, cfg["motion_dim"])

    def forward(self, x_t, t, style, seed, audio, text, style_keep, seed_keep):
        cfg = self.cfg
        B, M, D = x_t.shape
        N, C = cfg["n_seed"], cfg["latent_dim"]
        T = self.embed_timestep(t)  # (B, C)
        E = self.embed_style(style) * style_keep[:, None]  # masked on the output
        seed_fm = (seed * seed_keep[:, None, None]).permute(0, 2, 1).reshape(B, D * N)  # index d*N + n
        S = self.embed_text(seed_fm)
        z = torch.cat([E, S], dim=1) + T  # (B, C)
        A = self.WavEncoder.audio_feature_map(audio)
        if cfg["text_dim"] > 0:
            A = A + self.text_linear_encoder.text_feature_map(text)
        X = self.input_process.poseEmbedding(x_t)
        m = self.input_process2(torch.cat([z[:, None, :].expand(B, M, C), X, A], dim=2))
        m = rotary(m, cfg["local_heads"], 0)
        h = local_attention(m, cfg["local_heads"], cfg["attention_window"], cfg["dropout"], self.training)
        if cfg.get("local_residual", False):
            h = h + m
        s = rotary(torch.cat([z[:, None, :], h], dim=1), cfg["local_heads"], 0)
        s = self.seqTransEncoder(s)
        return self.output_process.poseFinal(s[:, 1:])


def read_inputs(path):
    """A dg-forward input file -> x_t, t, style, seed, audio, text, target, style_keep, seed_keep."""
    with h5py.File(path, "r") as f:
        get = lambda k: torch.from_numpy(np.asarray(f[k], dtype=np.float32))
        x_t, style, seed, audio = get("x_t"), get("style"), get("seed"), get("audio")
        t = torch.from_numpy(np.asarray(f["t"], dtype=np.int64))
        text = get("text") if "text" in f else None
        target = get("target") if "target" in f else None
        force = int(f.attrs.get("force_mask", 0))
        B = x_t.shape[0]
        style_keep = get("style_keep") if "style_keep" in f else torch.ones(B)
        seed_keep = get("seed_keep") if "seed_keep" in f else torch.ones(B)
        if force:
            style_keep, seed_keep = torch.zeros(B), torch.zeros(B)
    return x_t, t, style, seed, audio, text, target, style_keep, seed_keep


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--input", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--grad", action="store_true")
    ap.add_argument("--adamw-steps", type=int, default=0)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--weight-decay", type=float, default=1e-2)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)

    with h5py.File(args.checkpoint, "r") as ck:
        cfg = json.loads(ck.attrs["config"])
        model = Denoiser(cfg)
        stored = set()
        ck["model"].visititems(lambda n, o: stored.add(n) if isinstance(o, h5py.Dataset) else None)
        names = dict(model.named_parameters())
        if stored != set(names):
            sys.exit("parameter names differ: missing %s, unexpected %s"
                     % (sorted(set(names) - stored), sorted(stored - set(names))))
        with torch.no_grad():
            for n, p in names.items():
                v = torch.from_numpy(np.asarray(ck["model"][n], dtype=np.float32))
                if v.shape != p.shape:
                    sys.exit("shape of %s: file %s, model %s" % (n, tuple(v.shape), tuple(p.shape)))
                p.copy_(v)
    model.eval()

    x_t, t, style, seed, audio, text, target, style_keep, seed_keep = read_inputs(args.input)

    run = lambda: model(x_t, t, style, seed, audio, text, style_keep, seed_keep)
    with h5py.File(args.output, "w") as out:
        x0 = run()
        out["x0_hat"] = x0.detach().numpy()
        if args.grad:
            loss = F.smooth_l1_loss(x0, target, beta=1.0)
            loss.backward()
            out["loss"] = np.float32(loss.item())
            for n, p in model.named_parameters():
                out["grad/" + n] = p.grad.numpy()
        if args.adamw_steps > 0:
            opt = torch.optim.AdamW(model.parameters(), lr=args.lr, betas=(0.9, 0.999), eps=1e-8,
                                    weight_decay=args.weight_decay)
            losses = []
            for _ in range(args.adamw_steps):
                opt.zero_grad()
                loss = F.smooth_l1_loss(run(), target, beta=1.0)
                loss.backward()
                losses.append(loss.item())
                opt.step()
            out["adamw_losses"] = np.array(losses, dtype=np.float64)


if __name__ == "__main__":
    main()
