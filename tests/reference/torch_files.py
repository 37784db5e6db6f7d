#!/usr/bin/env python3
"""Writes .pt files with PyTorch in every form the C++ reader (src/tensor/torch_file) must take,
plus expected.h5 with each tensor's values (float64) for the test to compare against.

    torch_files.py OUT_DIR

Files written (all under OUT_DIR):
  Small-Model.pt     zip through a path (archive folder = the stem), {'cfg', 'model'}
  fileobj.pt         the same through a file object (archive folder = 'archive')
  legacy.pt          the same, _use_new_zipfile_serialization=False
  views.pt           shared storage, offsets, strides, a transpose, fp16/bf16/fp64/int64
  views_legacy.pt    the same in the legacy format
  cuda_params.pt     an OrderedDict state_dict of nn.Parameters on 'cuda:0' storages (zip, file object)
  evil.pt            a pickle naming os.system (must be refused, never run)
expected.h5: /<file stem>/<key> for every tensor; /cfg attributes for the config's values.
"""
import collections
import io
import os
import sys

import h5py
import torch
import torch.serialization


class Evil:
    def __reduce__(self):
        return (os.system, ("echo the reader executed the pickle >&2; exit 3",))


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    g = torch.Generator().manual_seed(5)
    model = collections.OrderedDict()
    model["conv.weight"] = torch.randn(4, 1, 3, generator=g)
    model["proj.weight"] = torch.randn(6, 4, generator=g)
    model["proj.bias"] = torch.randn(6, generator=g)
    model["scalar"] = torch.tensor(2.5)
    cfg = {"encoder_layers": 2, "encoder_embed_dim": 6, "layer_norm_first": True, "dropout": 0.1,
           "conv_feature_layers": "[(4,3,2)] * 2", "extractor_mode": "layer_norm", "unknown_key": None,
           "a_list": [1, 2.0, "x"], "big": 123456789012, "neg": -7}
    obj = {"cfg": cfg, "model": model}
    expected = {}

    torch.save(obj, os.path.join(out, "Small-Model.pt"))
    with open(os.path.join(out, "fileobj.pt"), "wb") as f:
        torch.save(obj, f)
    torch.save(obj, os.path.join(out, "legacy.pt"), _use_new_zipfile_serialization=False)
    for stem in ("Small-Model", "fileobj", "legacy"):
        expected[stem] = model

    base = torch.randn(200, generator=g)
    views = collections.OrderedDict()
    views["base"] = base
    views["offset"] = base[10:30].view(4, 5)             # shares base's storage at offset 10
    views["strided"] = base[1::3]                        # stride 3
    views["transposed"] = base[:60].view(6, 10).t()      # (10, 6), strides (1, 10)
    views["half"] = torch.randn(3, 7, generator=g).half()
    views["bf16"] = torch.randn(5, generator=g).bfloat16()
    views["double"] = torch.randn(2, 3, generator=g).double()
    views["long"] = torch.arange(-3, 9, dtype=torch.int64).view(3, 4)
    views["empty"] = torch.zeros(0, 4)
    torch.save(views, os.path.join(out, "views.pt"))
    torch.save(views, os.path.join(out, "views_legacy.pt"), _use_new_zipfile_serialization=False)
    expected["views"] = expected["views_legacy"] = views

    # A GPU-trained state_dict without a GPU: torch.save asks location_tag() where each storage
    # lives; answering 'cuda:0' writes exactly the persistent ids a CUDA run writes.
    params = collections.OrderedDict()
    params["layer.weight"] = torch.nn.Parameter(torch.randn(3, 2, generator=g))
    params["layer.bias"] = torch.nn.Parameter(torch.randn(3, generator=g))
    real_tag = torch.serialization.location_tag
    torch.serialization.location_tag = lambda storage: "cuda:0"
    try:
        buf = io.BytesIO()
        torch.save(params, buf)
    finally:
        torch.serialization.location_tag = real_tag
    with open(os.path.join(out, "cuda_params.pt"), "wb") as f:
        f.write(buf.getvalue())
    assert b"cuda:0" in buf.getvalue()
    expected["cuda_params"] = params

    torch.save({"model": Evil()}, os.path.join(out, "evil.pt"))

    with h5py.File(os.path.join(out, "expected.h5"), "w") as f:
        for stem, d in expected.items():
            for k, v in d.items():
                f[stem + "/" + k] = v.detach().double().numpy()
        for k, v in cfg.items():
            if isinstance(v, (int, float, str, bool)):
                f.attrs["cfg." + k] = v


if __name__ == "__main__":
    main()
