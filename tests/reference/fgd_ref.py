"""The Fréchet distance of two feature sets the way FID/FGD reference code computes it, with
scipy.linalg.sqrtm: the independent value tests/eval/test_fgd_reference.cpp checks dg-eval against.

usage: /usr/bin/python3 fgd_ref.py REAL.npy GENERATED.npy   ->  prints the distance
Each file is an (n, d) array; covariances are numpy.cov (unbiased)."""
import sys

import numpy as np
from scipy import linalg


def fid(real, gen):
    mu1, mu2 = real.mean(axis=0), gen.mean(axis=0)
    s1, s2 = np.cov(real, rowvar=False), np.cov(gen, rowvar=False)
    covmean, _ = linalg.sqrtm(s1.dot(s2), disp=False)
    if not np.isfinite(covmean).all():  # pytorch-fid's fallback for singular products
        offset = np.eye(s1.shape[0]) * 1e-10
        covmean = linalg.sqrtm((s1 + offset).dot(s2 + offset))
    covmean = covmean.real
    diff = mu1 - mu2
    return diff.dot(diff) + np.trace(s1) + np.trace(s2) - 2 * np.trace(covmean)


if __name__ == "__main__":
    a = np.load(sys.argv[1]).astype(np.float64)
    b = np.load(sys.argv[2]).astype(np.float64)
    print(repr(float(fid(a, b))))
