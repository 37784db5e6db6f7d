"""PyTorch side of `dg-bench dropout`: ns per element of a Bernoulli keep mask (what
torch.nn.functional.dropout draws, p = 0.1) of N elements on one thread. Prints
mask_ns_per_element=<value>."""
import sys
import time

import torch


def main():
    torch.set_num_threads(1)
    n = int(sys.argv[1])
    x = torch.empty(n)
    x.bernoulli_(0.9)
    times = []
    for _ in range(5):
        s = time.perf_counter()
        for _ in range(10):
            x.bernoulli_(0.9)
        times.append((time.perf_counter() - s) / 10)
    times.sort()
    print(f"mask_ns_per_element={1e9 * times[2] / n:.4f}", flush=True)


if __name__ == "__main__":
    with torch.no_grad():
        main()
