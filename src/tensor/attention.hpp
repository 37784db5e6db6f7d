// Scaled dot-product attention per (batch, head), fused: scores, softmax, probability dropout
// and the weighted sum in one pass over cache-sized blocks, reading the heads straight out of
// their interleaved channel layout (no permute copies).
//
// Layout. The input holds B·L rows of `in_stride` values. Head h of batch b reads
//   Q[i, :] = in[(b·L + i)·in_stride + q_off + h·hd  … + hd)      i = 0…L−1
// and likewise K (k_off) and V (v_off). The output row (b, i) of head h is written to
//   out[(b·L + i)·out_stride + h·hd … + hd).
// PyTorch's packed self-attention is in = qkv (B, L, 3C) with q_off 0, k_off C, v_off 2C;
// the cross-local attention of SPEC §1 is in = u (B, L, C) with q_off = k_off = v_off = 0.
//
// Masking. window == 0: every key is allowed. window w > 0: key j is allowed for query i iff
// j ≤ i and ⌊j/w⌋ ≥ ⌊i/w⌋ − 1 (causal, one window of look-back). Disallowed keys act as an
// additive −FLT_MAX: their probability is exactly 0 (the optimised kernel skips them; the
// reference adds −FLT_MAX). A query always allows itself, so no row is empty.
//
// Dropout on the probabilities: `mask` over element indices of (B, H, L, L), regenerated in
// the backward pass (never stored); an inactive mask means no dropout.
#pragma once
#include <cstdint>

#include "tensor/bf16.hpp"
#include "tensor/dropout_mask.hpp"

DG_NAMESPACE_BEGIN

struct AttentionLayout {
  int64_t batch = 0, len = 0, heads = 0, head_dim = 0;
  int64_t in_stride = 0, q_off = 0, k_off = 0, v_off = 0;
  int64_t out_stride = 0;
  int64_t window = 0;  // 0 = full attention
  double scale = 1;    // applied to ⟨q, k⟩

  // PyTorch's packed self-attention: in = qkv (B, L, 3·H·hd), full, scale 1/√hd.
  static AttentionLayout packed(int64_t batch, int64_t len, int64_t heads, int64_t head_dim);
  // q = k = v = in (B, L, H·hd), window w (0 = full), scale 1/√hd: the cross-local attention.
  static AttentionLayout shared(int64_t batch, int64_t len, int64_t heads, int64_t head_dim, int64_t window);
};

//   in: (B·L, in_stride);  probs: (B, H, L, L) softmax before dropout, or nullptr (not kept:
//   the backward pass then recomputes it from q and k, which costs one small product per
//   head and saves B·H·L² values per layer);  out: (B·L, out_stride), head columns overwritten.
// precision: the products' (autocast, autograd/autocast.hpp): bf16 rounds their operands (q, k,
// v, the probabilities and the gradients) and sums in float32 where the CPU has AVX512-BF16;
// the softmax and everything else stays float32.
void attention_forward(const AttentionLayout& s, const real* in, const DropoutMask& mask, real* probs, real* out,
                       Precision precision = Precision::Float32);
// Queries i0 … i1 − 1 of batch b, every head, without dropout, on the calling thread: for a
// caller that splits the query rows over its own team (encoder_inference).
//   scratch: (i1 − i0, L) values;  out rows (b·L + i0 … b·L + i1 − 1) written.
void attention_forward_rows(const AttentionLayout& s, const real* in, int64_t b, int64_t i0, int64_t i1,
                            real* scratch, real* out);
// probs: what the forward pass stored, or nullptr to recompute.
// dout: (B·L, out_stride);  din: (B·L, in_stride), the head columns overwritten (q, k and v
// that share columns get the sum of their gradients).
void attention_backward(const AttentionLayout& s, const real* in, const DropoutMask& mask,
                        const real* probs, const real* dout, real* din, Precision precision = Precision::Float32);

// The naive reference: explicit loops, the −FLT_MAX additive mask and a full softmax.
void attention_forward_ref(const AttentionLayout& s, const real* in, const DropoutMask& mask, real* probs,
                           real* out);
void attention_backward_ref(const AttentionLayout& s, const real* in, const DropoutMask& mask,
                            const real* probs, const real* dout, real* din);

// The allowed key range [first, i] of query i (window > 0), [0, L) otherwise.
inline int64_t attention_first_key(int64_t i, int64_t window) {
  if (window <= 0) return 0;
  const int64_t w = i / window - 1;
  return w < 0 ? 0 : w * window;
}
inline int64_t attention_last_key(int64_t i, int64_t len, int64_t window) { return window <= 0 ? len - 1 : i; }

DG_NAMESPACE_END
