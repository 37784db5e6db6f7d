#!/usr/bin/python3
"""PyTorch reference of WavLM's eval-mode extract_features, written from docs/wavlm.md (upstream's
module structure and state_dict names; no downloads, random weights).

    wavlm_ref.py make --config small|small-base|tiny-50fps|large --out M.pt [--variant path|fileobj|legacy|views] [--seed S]
    wavlm_ref.py run --model M.pt --wav IN.npy --out FEATURES.npy [--threads N] [--repeat R]
    wavlm_ref.py suite --dir D     (the small parity tests' files, in one process; see suite())

`make` writes {'cfg', 'model'} as Microsoft's WavLM-Large.pt has it (random weights; LayerNorm
affines and grep_a perturbed so that they matter). Variants: torch.save through a path (archive
folder = the stem), a file object ('archive/'), the legacy format, or 'views' (q/k/v of each
layer slices of one shared storage, fc1 weights transposed views: offsets and strides), all with
extra unknown cfg keys. `run` loads the file with torch.load, builds the model from its cfg,
loads the weights strictly and writes the final features (frames, dim) for the float32 waveform.
With --repeat it prints seconds per forward (min of R) as `seconds=...`, and the process's CPU
seconds (all threads, min of R) as `cpu_seconds=...`.
"""
import argparse
import collections
import math
import sys
import time

try:
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
except ImportError:
    print("torch is not importable", file=sys.stderr)
    sys.exit(3)
import numpy as np

CONFIGS = {
    "large": dict(extractor_mode="layer_norm", encoder_layers=24, encoder_embed_dim=1024, encoder_ffn_embed_dim=4096,
                  encoder_attention_heads=16, activation_fn="gelu", layer_norm_first=True,
                  conv_feature_layers="[(512,10,5)] + [(512,3,2)] * 4 + [(512,2,2)] * 2", conv_bias=False,
                  conv_pos=128, conv_pos_groups=16, relative_position_embedding=True, num_buckets=320,
                  max_distance=800, gru_rel_pos=True, normalize=True, dropout=0.0, feature_grad_mult=1.0),
    # Large's structure at small widths; max_distance 40 so a short input reaches the capped buckets.
    "small": dict(extractor_mode="layer_norm", encoder_layers=2, encoder_embed_dim=48, encoder_ffn_embed_dim=96,
                  encoder_attention_heads=4, layer_norm_first=True,
                  conv_feature_layers="[(32,10,5)] + [(32,3,2)] * 2 + [(32,2,2)]", conv_pos=16, conv_pos_groups=4,
                  relative_position_embedding=True, num_buckets=32, max_distance=40, gru_rel_pos=True),
    # Large's structure and frame rate (hop 320, 50 fps) at tiny widths: fast enough for a dataset
    # build, a training run and sampling in seconds (tests/apps/test_wavlm_dataset.cpp).
    "tiny-50fps": dict(extractor_mode="layer_norm", encoder_layers=2, encoder_embed_dim=32, encoder_ffn_embed_dim=64,
                       encoder_attention_heads=4, layer_norm_first=True,
                       conv_feature_layers="[(16,10,5)] + [(16,3,2)] * 4 + [(16,2,2)] * 2", conv_pos=16,
                       conv_pos_groups=4, relative_position_embedding=True, num_buckets=320, max_distance=800,
                       gru_rel_pos=True),
    # Base's structure: GroupNorm front end, post-LN, an odd position kernel, conv bias, no
    # projection (conv dim = embed dim); default num_buckets/max_distance (missing keys).
    "small-base": dict(extractor_mode="default", encoder_layers=2, encoder_embed_dim=32, encoder_ffn_embed_dim=64,
                       encoder_attention_heads=2, layer_norm_first=False, conv_bias=True,
                       conv_feature_layers="[(32,10,5)]+[(32,3,2)]*2", conv_pos=15, conv_pos_groups=4,
                       relative_position_embedding=True, gru_rel_pos=True),
}
DEFAULTS = dict(extractor_mode="default", encoder_layers=12, encoder_embed_dim=768, encoder_ffn_embed_dim=3072,
                encoder_attention_heads=12, activation_fn="gelu", layer_norm_first=False,
                conv_feature_layers="[(512,10,5)] + [(512,3,2)] * 4 + [(512,2,2)] * 2", conv_bias=False,
                conv_pos=128, conv_pos_groups=16, relative_position_embedding=False, num_buckets=320,
                max_distance=1280, gru_rel_pos=False)


class TransposeLast(nn.Module):
    def forward(self, x):
        return x.transpose(-2, -1)


class ConvFeatureExtraction(nn.Module):
    def __init__(self, layers, mode, bias):
        super().__init__()
        self.conv_layers = nn.ModuleList()
        in_d = 1
        for i, (dim, k, s) in enumerate(layers):
            conv = nn.Conv1d(in_d, dim, k, stride=s, bias=bias)
            nn.init.kaiming_normal_(conv.weight)
            if mode == "layer_norm":
                block = nn.Sequential(conv, nn.Dropout(0.0),
                                      nn.Sequential(TransposeLast(), nn.LayerNorm(dim), TransposeLast()), nn.GELU())
            elif i == 0:
                block = nn.Sequential(conv, nn.Dropout(0.0), nn.GroupNorm(dim, dim, affine=True), nn.GELU())
            else:
                block = nn.Sequential(conv, nn.Dropout(0.0), nn.GELU())
            self.conv_layers.append(block)
            in_d = dim

    def forward(self, x):  # (B, N) -> (B, C, T)
        x = x.unsqueeze(1)
        for block in self.conv_layers:
            x = block(x)
        return x


class Attention(nn.Module):
    def __init__(self, D, H, rel_bias, num_buckets, max_distance, gru):
        super().__init__()
        self.H, self.d = H, D // H
        self.num_buckets, self.max_distance = num_buckets, max_distance
        if rel_bias:
            self.relative_attention_bias = nn.Embedding(num_buckets, H)
        self.k_proj, self.v_proj, self.q_proj, self.out_proj = (nn.Linear(D, D) for _ in range(4))
        self.gru = gru
        if gru:
            self.grep_linear = nn.Linear(self.d, 8)
            self.grep_a = nn.Parameter(torch.ones(1, H, 1, 1))

    def bucket(self, rel):  # upstream's _relative_positions_bucket, bidirectional
        nb = self.num_buckets // 2
        buckets = (rel > 0).to(torch.long) * nb
        rel = torch.abs(rel)
        max_exact = nb // 2
        is_small = rel < max_exact
        large = max_exact + (torch.log(rel.float() / max_exact) / math.log(self.max_distance / max_exact)
                             * (nb - max_exact)).to(torch.long)
        large = torch.min(large, torch.full_like(large, nb - 1))
        return buckets + torch.where(is_small, rel, large)

    def position_bias(self, T):  # (H, T, T): P[n, i, j] = E[bucket(j - i), n]
        pos = torch.arange(T)
        rel = pos[None, :] - pos[:, None]
        return self.relative_attention_bias(self.bucket(rel)).permute(2, 0, 1)

    def forward(self, h, P):  # h (B, T, D); P (H, T, T) or None
        B, T, D = h.shape
        split = lambda x: x.view(B, T, self.H, self.d).permute(0, 2, 1, 3)  # (B, H, T, d)
        q = split(self.q_proj(h) * self.d ** -0.5)
        k, v = split(self.k_proj(h)), split(self.v_proj(h))
        logits = q @ k.transpose(-2, -1)
        if P is not None:
            if self.gru:
                z = self.grep_linear(split(h)).view(B, self.H, T, 2, 4).sum(-1)
                a, b = torch.sigmoid(z).chunk(2, dim=-1)  # (B, H, T, 1) each
                G = a * (b * self.grep_a - 1.0) + 2.0
                logits = logits + G * P[None]
            else:
                logits = logits + P[None]
        out = torch.softmax(logits, dim=-1) @ v  # (B, H, T, d)
        return self.out_proj(out.permute(0, 2, 1, 3).reshape(B, T, D))


class Layer(nn.Module):
    def __init__(self, c, first):
        super().__init__()
        D = c["encoder_embed_dim"]
        self.pre = c["layer_norm_first"]
        self.self_attn = Attention(D, c["encoder_attention_heads"], c["relative_position_embedding"] and first,
                                   c["num_buckets"], c["max_distance"], c["gru_rel_pos"])
        self.self_attn_layer_norm = nn.LayerNorm(D)
        self.fc1 = nn.Linear(D, c["encoder_ffn_embed_dim"])
        self.fc2 = nn.Linear(c["encoder_ffn_embed_dim"], D)
        self.final_layer_norm = nn.LayerNorm(D)

    def forward(self, x, P):
        ffn = lambda u: self.fc2(F.gelu(self.fc1(u)))
        if self.pre:
            x = x + self.self_attn(self.self_attn_layer_norm(x), P)
            return x + ffn(self.final_layer_norm(x))
        x = self.self_attn_layer_norm(x + self.self_attn(x, P))
        return self.final_layer_norm(x + ffn(x))


class Encoder(nn.Module):
    def __init__(self, c):
        super().__init__()
        D, K = c["encoder_embed_dim"], c["conv_pos"]
        conv = nn.Conv1d(D, D, K, padding=K // 2, groups=c["conv_pos_groups"])
        nn.init.normal_(conv.weight, mean=0, std=math.sqrt(4 / (K * D)))
        nn.init.constant_(conv.bias, 0)
        self.pos_conv = nn.Sequential(nn.utils.weight_norm(conv, name="weight", dim=2), nn.GELU())
        self.K = K
        self.layers = nn.ModuleList([Layer(c, i == 0) for i in range(c["encoder_layers"])])
        self.layer_norm = nn.LayerNorm(D)
        self.pre = c["layer_norm_first"]

    def forward(self, x):
        pos = self.pos_conv[0](x.transpose(1, 2))
        if self.K % 2 == 0:
            pos = pos[:, :, :-1]  # SamePad
        x = x + self.pos_conv[1](pos).transpose(1, 2)
        if not self.pre:
            x = self.layer_norm(x)
        attn0 = self.layers[0].self_attn
        P = attn0.position_bias(x.shape[1]) if hasattr(attn0, "relative_attention_bias") else None
        for layer in self.layers:
            x = layer(x, P)
        return self.layer_norm(x) if self.pre else x


class WavLM(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        c = dict(DEFAULTS)
        c.update({k: v for k, v in cfg.items() if k in DEFAULTS})
        layers = eval(c["conv_feature_layers"])  # as upstream does; our own strings only
        D, C = c["encoder_embed_dim"], layers[-1][0]
        self.mask_emb = nn.Parameter(torch.empty(D).uniform_())
        self.feature_extractor = ConvFeatureExtraction(layers, c["extractor_mode"], c["conv_bias"])
        self.post_extract_proj = nn.Linear(C, D) if C != D else None
        self.encoder = Encoder(c)
        self.layer_norm = nn.LayerNorm(C)

    def extract_features(self, wav):  # (B, N) -> (B, T, D)
        x = self.feature_extractor(wav).transpose(1, 2)
        x = self.layer_norm(x)
        if self.post_extract_proj is not None:
            x = self.post_extract_proj(x)
        return self.encoder(x)


def make(args):
    torch.manual_seed(args.seed)
    cfg = dict(CONFIGS[args.config])
    cfg["some_future_key"] = [1, 2]  # unknown keys must be ignored
    cfg["mask_prob"] = 0.65
    model = WavLM(cfg)
    with torch.no_grad():
        for n, p in model.named_parameters():
            if n.endswith("norm.weight") or ".2.1.weight" in n or n.endswith(".2.weight") or n.endswith("grep_a"):
                p.mul_(1 + 0.2 * torch.randn_like(p))
            elif n.endswith("norm.bias") or ".2.1.bias" in n or n.endswith(".2.bias") or "relative_attention" in n:
                p.add_(0.2 * torch.randn_like(p))
    sd = collections.OrderedDict((k, v.detach().clone()) for k, v in model.state_dict().items())
    sd._metadata = model.state_dict()._metadata
    if args.variant == "views":
        for l in range(cfg["encoder_layers"]):
            p = "encoder.layers.%d.self_attn." % l
            big = torch.cat([sd[p + "k_proj.weight"], sd[p + "v_proj.weight"], sd[p + "q_proj.weight"]])
            D = sd[p + "k_proj.weight"].shape[0]
            sd[p + "k_proj.weight"], sd[p + "v_proj.weight"], sd[p + "q_proj.weight"] = big[:D], big[D:2 * D], big[2 * D:]
            f = "encoder.layers.%d.fc1.weight" % l
            sd[f] = sd[f].t().contiguous().t()
    obj = {"cfg": cfg, "model": sd}
    if args.variant == "fileobj" or args.variant == "views":
        with open(args.out, "wb") as fh:
            torch.save(obj, fh)
    elif args.variant == "legacy":
        torch.save(obj, args.out, _use_new_zipfile_serialization=False)
    else:
        torch.save(obj, args.out)


def suite(args):
    """Everything the small parity tests need, in one process: small.{path,fileobj,legacy,views}.pt
    (one set of weights in four forms), base.pt, bad.pt (names and shapes broken), and
    small.ref.npy / base.ref.npy, the features of wav.npy / wav_base.npy."""
    d = args.dir
    for variant in ("path", "fileobj", "legacy", "views"):
        make(argparse.Namespace(seed=0, config="small", variant=variant, out="%s/small_%s.pt" % (d, variant)))
    make(argparse.Namespace(seed=1, config="small-base", variant="path", out=d + "/base.pt"))
    ck = torch.load(d + "/small_path.pt")
    m = ck["model"]
    del m["encoder.layers.1.fc2.bias"]
    m["encoder.layers.0.fc1.weight"] = torch.zeros(3, 3)
    m["extra.weight"] = torch.zeros(2)
    torch.save(ck, d + "/bad.pt")
    for name, wav in (("small", "wav"), ("base", "wav_base")):
        outs = []
        files = ["small_%s" % v for v in ("path", "fileobj", "legacy", "views")] if name == "small" else ["base"]
        for f in files:
            outs.append(forward("%s/%s.pt" % (d, f), "%s/%s.npy" % (d, wav)))
        assert all(torch.equal(outs[0], o) for o in outs[1:]), "PyTorch reads the variants differently"
        np.save("%s/%s.ref.npy" % (d, name), outs[0].numpy().astype(np.float32))
    ck = torch.load(d + "/small_path.pt")
    model = WavLM(ck["cfg"])
    model.load_state_dict(ck["model"], strict=True)
    model.eval()
    with torch.no_grad():
        np.save(d + "/windows.ref.npy", dsg_windows(model, np.load(d + "/wav_long.npy")).numpy().astype(np.float32))


def dsg_windows(model, wav):
    """DSG's sample.py: whole 80-frame chunks of 64,000 samples, each with 6,400 samples of left
    context (zeros first), WavLM, then linear interpolation (align_corners) to 88 frames."""
    n_frames = len(wav) * 20 // 16000 // 80 * 80
    chunks = wav[:n_frames * 800].reshape(-1, 64000)
    out = []
    for i, c in enumerate(chunks):
        ctx = np.zeros(6400, dtype=np.float32) if i == 0 else chunks[i - 1][-6400:]
        x = torch.from_numpy(np.concatenate([ctx, c]).astype(np.float32))[None]
        rep = model.extract_features(x)  # (1, 219-ish, D)
        rep = F.interpolate(rep.transpose(1, 2), size=88, mode="linear", align_corners=True).transpose(1, 2)
        out.append(rep[0])
    return torch.stack(out)


def forward(model_path, wav_path):
    ck = torch.load(model_path, map_location="cpu")
    model = WavLM(ck["cfg"])
    model.load_state_dict(ck["model"], strict=True)
    model.eval()
    wav = torch.from_numpy(np.load(wav_path).astype(np.float32))[None]
    with torch.no_grad():
        return model.extract_features(wav)[0]


def run(args):
    torch.set_num_threads(args.threads)
    ck = torch.load(args.model, map_location="cpu")
    model = WavLM(ck["cfg"])
    model.load_state_dict(ck["model"], strict=True)
    model.eval()
    wav = torch.from_numpy(np.load(args.wav).astype(np.float32))[None]
    with torch.no_grad():
        best = best_cpu = None
        for _ in range(max(1, args.repeat)):
            t0, c0 = time.perf_counter(), time.process_time()
            rep = model.extract_features(wav)[0]
            dt, dc = time.perf_counter() - t0, time.process_time() - c0
            best = dt if best is None else min(best, dt)
            best_cpu = dc if best_cpu is None else min(best_cpu, dc)
    if args.repeat:
        print("seconds=%.4f" % best)
        print("cpu_seconds=%.4f" % best_cpu)
    if args.out:
        np.save(args.out, rep.numpy().astype(np.float32))


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("make")
    m.add_argument("--config", choices=sorted(CONFIGS), required=True)
    m.add_argument("--out", required=True)
    m.add_argument("--variant", choices=["path", "fileobj", "legacy", "views"], default="path")
    m.add_argument("--seed", type=int, default=0)
    r = sub.add_parser("run")
    r.add_argument("--model", required=True)
    r.add_argument("--wav", required=True)
    r.add_argument("--out", default="")
    r.add_argument("--threads", type=int, default=2)
    r.add_argument("--repeat", type=int, default=0)
    s = sub.add_parser("suite")
    s.add_argument("--dir", required=True)
    args = ap.parse_args()
    torch.set_num_threads(2)
    {"make": make, "run": run, "suite": suite}[args.cmd](args)


if __name__ == "__main__":
    main()
