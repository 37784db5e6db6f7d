#include "train/emotion_seeds.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

Tensor emotion_seed_means(const WindowDataset& windows, int64_t n_seed, int64_t n_styles) {
  DG_CHECK(n_seed >= 1 && n_styles >= 1, "emotion seeds: need n_seed >= 1 and at least one style");
  DG_CHECK(windows.size() >= 1, "emotion seeds: the split has no windows");
  const int64_t n = windows.size();
  std::vector<double> sum;      // (S, N, D) accumulated in double: thousands of windows
  std::vector<int64_t> count(n_styles, 0);
  int64_t D = 0;
  constexpr int64_t kChunk = 256;  // windows per batch read: bounded memory in stream mode
  for (int64_t first = 0; first < n; first += kChunk) {
    std::vector<int64_t> ids(std::min(kChunk, n - first));
    std::iota(ids.begin(), ids.end(), first);
    const TrainBatch b = windows.batch(ids);
    const int64_t M = b.motion.dim(1);
    if (sum.empty()) {
      D = b.motion.dim(2);
      DG_CHECK(M >= n_seed, "emotion seeds: windows of ", M, " frames are shorter than the ", n_seed, "-frame seed");
      sum.assign(n_styles * n_seed * D, 0.0);
    }
    DG_CHECK(b.style.dim(1) == n_styles, "emotion seeds: the batches have ", b.style.dim(1), " styles, expected ", n_styles);
    for (int64_t i = 0; i < b.batch(); ++i) {
      const real* onehot = b.style.data() + i * n_styles;                  // (S)
      const int64_t s = std::max_element(onehot, onehot + n_styles) - onehot;
      const real* seed = b.motion.data() + i * M * D;                      // (N, D): the window's first N frames
      double* acc = sum.data() + s * n_seed * D;
      for (int64_t k = 0; k < n_seed * D; ++k) acc[k] += seed[k];
      ++count[s];
    }
  }
  Tensor means = Tensor::zeros(Shape{n_styles, n_seed, std::max<int64_t>(D, 1)}, "emotion_seeds");  // (S, N, D)
  for (int64_t s = 0; s < n_styles; ++s)
    if (count[s] > 0)
      for (int64_t k = 0; k < n_seed * D; ++k)
        means.data()[s * n_seed * D + k] = static_cast<real>(sum[s * n_seed * D + k] / static_cast<double>(count[s]));
  return means;
}

DG_NAMESPACE_END
