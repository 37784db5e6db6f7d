"""PyTorch side of `dg-bench sample`: the median batch-1 (and batch-2) eval forward of the
reference denoiser (tests/reference/denoiser_ref.py) at the full DSG size, under no_grad.
Usage: sample_forward.py THREADS. Prints forward_b1_ms=<v> and forward_b2_ms=<v>."""
import os
import sys
import time

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "reference"))
from denoiser_ref import Denoiser  # noqa: E402

CFG = dict(motion_dim=1141, audio_dim=1024, text_dim=0, n_poses=88, n_seed=8, latent_dim=256, style_latent=64,
           audio_latent=64, layers=8, heads=4, ff_size=1024, local_heads=8, attention_window=11, dropout=0.1,
           max_timesteps=5000, styles=["Happy", "Sad", "Neutral", "Old", "Angry", "Relaxed"])


def forward_ms(model, B):
    c = CFG
    x = torch.randn(B, c["n_poses"], c["motion_dim"])
    t = torch.full((B,), 500, dtype=torch.long)
    style = torch.zeros(B, 6)
    style[:, 0] = 1
    seed = torch.randn(B, c["n_seed"], c["motion_dim"])
    audio = torch.randn(B, c["n_poses"], c["audio_dim"])
    keep = torch.ones(B)
    with torch.no_grad():
        for _ in range(5):
            model(x, t, style, seed, audio, None, keep, keep)
        times = []
        for _ in range(30):
            s = time.perf_counter()
            model(x, t, style, seed, audio, None, keep, keep)
            times.append(time.perf_counter() - s)
    times.sort()
    return 1000 * times[len(times) // 2]


def main():
    torch.set_num_threads(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
    torch.manual_seed(0)
    model = Denoiser(CFG).eval()
    print(f"forward_b1_ms={forward_ms(model, 1):.3f}")
    print(f"forward_b2_ms={forward_ms(model, 2):.3f}")


if __name__ == "__main__":
    main()
