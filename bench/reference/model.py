"""PyTorch side of `dg-bench model`: the full DSG denoiser (tests/reference/denoiser_ref.py)
at 2 threads. Prints train_samples_per_s=, forward_ms_b1=, forward_ms_b2=, peak_rss_mb=.

Usage: model.py [--batch 64] [--steps 3] [--threads 2]"""
import argparse
import os
import resource
import sys
import time

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "reference"))
from denoiser_ref import Denoiser  # noqa: E402

CONFIG = {"text_dim": 0, "audio_dim": 1024, "motion_dim": 1141, "n_poses": 88, "n_seed": 8, "latent_dim": 256,
          "style_latent": 64, "audio_latent": 64, "layers": 8, "heads": 4, "ff_size": 1024, "local_heads": 8,
          "attention_window": 11, "dropout": 0.1, "cond_mask_prob": 0.1, "max_timesteps": 5000,
          "styles": ["Happy", "Sad", "Neutral", "Old", "Angry", "Relaxed"]}


def inputs(B, c):
    g = torch.Generator().manual_seed(0)
    r = lambda *s: torch.randn(*s, generator=g)
    style = torch.zeros(B, 6)
    style[torch.arange(B), torch.arange(B) % 6] = 1
    return (r(B, c["n_poses"], c["motion_dim"]), torch.randint(0, 1000, (B,), generator=g), style,
            r(B, c["n_seed"], c["motion_dim"]), r(B, c["n_poses"], c["audio_dim"]), None)


def median_time(fn, reps):
    """Median wall seconds per call after a warm-up, and mean process CPU seconds per call."""
    fn()
    times = []
    c0 = time.process_time()
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    cpu = (time.process_time() - c0) / reps
    times.sort()
    return times[len(times) // 2], cpu


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    model = Denoiser(CONFIG)
    opt = torch.optim.AdamW(model.parameters(), lr=3e-5, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.0)
    B = a.batch
    x_t, t, style, seed, audio, text = inputs(B, CONFIG)
    target = torch.randn(B, CONFIG["n_poses"], CONFIG["motion_dim"])

    def train_step():
        model.train()
        keep_style = torch.bernoulli(torch.full((B,), 0.9))
        keep_seed = torch.bernoulli(torch.full((B,), 0.9))
        opt.zero_grad()
        loss = F.smooth_l1_loss(model(x_t, t, style, seed, audio, text, keep_style, keep_seed), target, beta=1.0)
        loss.backward()
        opt.step()

    step, step_cpu = median_time(train_step, a.steps)
    print(f"train_samples_per_s={B / step:.3f}", flush=True)
    print(f"train_cpu_s_per_step={step_cpu:.3f}", flush=True)
    model.eval()
    with torch.no_grad():
        for b in (1, 2):
            x, tt, s, sd, au, tx = inputs(b, CONFIG)
            ones = torch.ones(b)
            sec, cpu = median_time(lambda: model(x, tt, s, sd, au, tx, ones, ones), 30)
            print(f"forward_ms_b{b}={1e3 * sec:.3f}", flush=True)
            print(f"forward_cpu_ms_b{b}={1e3 * cpu:.3f}", flush=True)
    print(f"peak_rss_mb={resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.1f}", flush=True)


if __name__ == "__main__":
    main()
