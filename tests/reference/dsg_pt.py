#!/usr/bin/python3
"""Writes a denoiser checkpoint the way DSG's TrainLoop.save() does, and the PyTorch prediction
on a dg-forward input, for the dg-import parity test.

    dsg_pt.py --config JSON --out MODEL.pt --input IN.h5 --output OUT.h5 [--seed S] [--naming dsg|deepgesture]

MODEL.pt is the bare state_dict (an OrderedDict with _metadata) in which every parameter is the
live nn.Parameter, plus MDM's three buffers (sequence_pos_encoder.pe shared with
embed_timestep.sequence_pos_encoder.pe, rel_pos.inv_freq), saved through a file object (archive
folder 'archive/') with every storage on 'cuda:0', as a GPU run writes it. OUT.h5 gets x0_hat of
the same model in eval mode.
"""
import argparse
import collections
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import denoiser_ref  # noqa: E402  (exits 3 when torch is missing)
import h5py  # noqa: E402
import torch  # noqa: E402
import torch.serialization  # noqa: E402

OHGESTURE = {"WavEncoder.": "speech_linear_encoder.", "embed_style.": "style_linear_encoder.",
             "embed_text.": "seed_gesture_linear."}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--input", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--naming", choices=["dsg", "deepgesture"], default="dsg")
    args = ap.parse_args()
    torch.set_num_threads(2)
    cfg = json.loads(args.config)
    torch.manual_seed(args.seed)
    model = denoiser_ref.Denoiser(cfg)
    with torch.no_grad():  # LayerNorms away from 1/0, so a swapped weight and bias would show
        for n, p in model.named_parameters():
            if "norm" in n:
                p.add_(0.1 * torch.randn_like(p))
    model.eval()

    C, rows = cfg["latent_dim"], cfg["max_timesteps"]
    pe = torch.zeros(rows, C)  # MDM's PositionalEncoding, in float32 as PyTorch computes it
    position = torch.arange(0, rows, dtype=torch.float).unsqueeze(1)
    div_term = torch.exp(torch.arange(0, C, 2).float() * (-math.log(10000.0) / C))
    pe[:, 0::2] = torch.sin(position * div_term)
    pe[:, 1::2] = torch.cos(position * div_term)
    pe = pe.unsqueeze(0).transpose(0, 1)  # (rows, 1, C)
    hd = C // cfg["local_heads"]
    inv_freq = 1.0 / (10000 ** (torch.arange(0, hd, 2).float() / hd))

    sd = collections.OrderedDict()
    sd["sequence_pos_encoder.pe"] = pe
    for n, p in model.named_parameters():
        if n.startswith("embed_style."):
            sd["embed_timestep.sequence_pos_encoder.pe"] = pe  # the same tensor again
        sd[n] = p  # the live Parameter, as master_params_to_state_dict leaves it
    sd["rel_pos.inv_freq"] = inv_freq
    if args.naming == "deepgesture":
        renamed = collections.OrderedDict()
        for n, v in sd.items():
            for ours, theirs in OHGESTURE.items():
                if n.startswith(ours):
                    n = theirs + n[len(ours):]
            renamed[n] = v
        sd = renamed
    sd._metadata = collections.OrderedDict([("", {"version": 1})])

    real_tag = torch.serialization.location_tag
    torch.serialization.location_tag = lambda storage: "cuda:0"
    try:
        with open(args.out, "wb") as f:
            torch.save(sd, f)
    finally:
        torch.serialization.location_tag = real_tag

    x_t, t, style, seed, audio, text, _, style_keep, seed_keep = denoiser_ref.read_inputs(args.input)
    with torch.no_grad(), h5py.File(args.output, "w") as out:
        out["x0_hat"] = model(x_t, t, style, seed, audio, text, style_keep, seed_keep).numpy()


if __name__ == "__main__":
    main()
