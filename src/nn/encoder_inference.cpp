#include "nn/encoder_inference.hpp"

#include <omp.h>

#include <algorithm>
#include <vector>

#include "tensor/activations.hpp"
#include "tensor/attention.hpp"
#include "tensor/error.hpp"
#include "tensor/fused.hpp"
#include "tensor/layernorm.hpp"
#include "tensor/tensor.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
// x = LayerNorm(x + a) over `rows` rows; a is overwritten with the sum.
void residual_layernorm(real* x, real* a, const real* weight, const real* bias, int64_t rows, int64_t C, double eps,
                        std::vector<real>& stats) {
  for (int64_t i = 0; i < rows * C; ++i) a[i] += x[i];
  stats.resize(static_cast<size_t>(2 * rows));
  layernorm_forward(a, weight, bias, x, stats.data(), stats.data() + rows, rows, C, eps);
}

// Scratch for the whole stack, allocated once per call. Tensors, not std::vector: 64-byte
// aligned storage keeps Eigen's vectorised reductions (the softmax sums) in the same order on
// every call, so the same input gives the same bits.
struct Buffers {
  explicit Buffers(const EncoderShape& s)
      : rows(s.batch * s.len),
        qkv{Tensor::empty(Shape{rows, 3 * s.width}), Tensor::empty(Shape{rows, 3 * s.width})},  // 2 × (B·L, 3C)
        heads(Tensor::empty(Shape{rows, s.width})),   // (B·L, C) attention output before out_proj
        branch(Tensor::empty(Shape{rows, s.width})),  // (B·L, C) a projection, then the residual sum
        hidden(Tensor::empty(Shape{rows, s.ff})) {}   // (B·L, F)
  int64_t rows;
  Tensor qkv[2], heads, branch, hidden;
};

void check_layers(const EncoderShape& s, const std::vector<EncoderLayerWeights>& layers) {
  DG_CHECK(s.batch > 0 && s.len > 0 && s.heads > 0 && s.width % s.heads == 0 && s.ff > 0,
           "encoder_inference: bad shape B=", s.batch, " L=", s.len, " C=", s.width, " H=", s.heads, " F=", s.ff);
  for (size_t l = 0; l < layers.size(); ++l) {
    const EncoderLayerWeights& w = layers[l];
    auto fits = [](const PackedMatrix* p, int64_t n, int64_t k) { return p && p->rows() == n && p->cols() == k; };
    DG_CHECK(fits(w.in_proj, 3 * s.width, s.width) && fits(w.out_proj, s.width, s.width) &&
                 fits(w.linear1, s.ff, s.width) && fits(w.linear2, s.width, s.ff),
             "encoder_inference: layer ", l, " lacks packed weights of the right shapes");
  }
}
}  // namespace

void encoder_inference(const EncoderShape& s, const std::vector<EncoderLayerWeights>& layers, real* x) {
  check_layers(s, layers);
  const int64_t C = s.width, F = s.ff, L = s.len;
  const AttentionLayout layout = AttentionLayout::packed(s.batch, s.len, s.heads, s.width / s.heads);
  Buffers buf(s);
  const int team = omp_in_parallel() ? 1 : std::max(1, std::min<int>(num_threads(), static_cast<int>(buf.rows)));
#pragma omp parallel num_threads(team)
  {
    const int64_t id = omp_get_thread_num(), k = omp_get_num_threads();
    const int64_t r0 = buf.rows * id / k, r1 = buf.rows * (id + 1) / k, n = r1 - r0;  // this thread's rows
    Tensor scores = Tensor::empty(Shape{L, L});  // (≤ L, L) one head's probabilities, 64-byte aligned
    std::vector<real> stats;                     // (2n,) row mean and rstd, not kept
    for (size_t l = 0; l < layers.size(); ++l) {
      const EncoderLayerWeights& w = layers[l];
      real* qkv = buf.qkv[l % 2].data();
      gemm_packed(n, x + r0 * C, C, *w.in_proj, w.in_proj_bias, qkv + r0 * 3 * C, 3 * C);
#pragma omp barrier
      // Attention of this thread's query rows, which may span several batch elements.
      for (int64_t r = r0; r < r1;) {
        const int64_t b = r / L, i0 = r % L, i1 = std::min(L, i0 + (r1 - r));
        attention_forward_rows(layout, qkv, b, i0, i1, scores.data(), buf.heads.data());
        r += i1 - i0;
      }
      real* a = buf.branch.data() + r0 * C;  // (n, C)
      real* h = buf.hidden.data() + r0 * F;  // (n, F)
      gemm_packed(n, buf.heads.data() + r0 * C, C, *w.out_proj, w.out_proj_bias, a, C);
      residual_layernorm(x + r0 * C, a, w.norm1_weight, w.norm1_bias, n, C, s.eps, stats);
      gemm_packed(n, x + r0 * C, C, *w.linear1, w.linear1_bias, h, F);
      gelu_forward(h, h, n * F);
      gemm_packed(n, h, F, *w.linear2, w.linear2_bias, a, C);
      residual_layernorm(x + r0 * C, a, w.norm2_weight, w.norm2_bias, n, C, s.eps, stats);
    }
  }
}

DG_NAMESPACE_END
