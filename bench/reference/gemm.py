"""PyTorch side of `dg-bench gemm`: GFLOP/s of torch.matmul for the shapes given as
i:ta:tb:M:N:K arguments, at 1 and 2 threads. Prints gflops_<i>_t<threads>=<value>."""
import sys
import time

import torch


def gflops(ta, tb, M, N, K):
    a = torch.randn(K, M).t() if ta else torch.randn(M, K)
    b = torch.randn(N, K).t() if tb else torch.randn(K, N)
    torch.matmul(a, b)
    t0 = time.perf_counter()
    torch.matmul(a, b)
    once = max(time.perf_counter() - t0, 1e-9)
    inner = max(1, int(0.4 / 5 / once))
    times = []
    for _ in range(5):
        s = time.perf_counter()
        for _ in range(inner):
            torch.matmul(a, b)
        times.append((time.perf_counter() - s) / inner)
    times.sort()
    return 2.0 * M * N * K / times[len(times) // 2] / 1e9


def main():
    for threads in (1, 2):
        torch.set_num_threads(threads)
        for spec in sys.argv[1:]:
            i, ta, tb, M, N, K = (int(v) for v in spec.split(":"))
            print(f"gflops_{i}_t{threads}={gflops(ta, tb, M, N, K):.3f}", flush=True)


if __name__ == "__main__":
    with torch.no_grad():
        main()
