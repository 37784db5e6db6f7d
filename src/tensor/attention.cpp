#include "tensor/attention.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

#include "tensor/gemm_bf16.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
using Mat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Strided = Eigen::OuterStride<>;
using CView = Eigen::Map<const Mat, 0, Strided>;  // a head's (L, hd) rows inside wider rows
using MView = Eigen::Map<Mat, 0, Strided>;
using CBlock = Eigen::Map<const Mat>;  // a contiguous (L, L) block
using MBlock = Eigen::Map<Mat>;

int64_t pair_cost(const AttentionLayout& s) { return 6 * s.len * s.len * s.head_dim; }

// One product of a (batch, head) pair in bf16 with float32 sums, on the calling thread (the
// pairs are split over the team): C (M, N) [+]= op(A) · op(B), op(A)[i][k] = A[i·asr + k·ask],
// op(B)[k][j] = B[k·bsk + j·bsn], C rows ldc apart. op(B) is packed into `panels` for the call
// (at most a few KB at the model's shapes, 64-byte aligned inside it), op(A) rounded as the loop
// reaches it.
void product_bf16(int64_t M, int64_t N, int64_t K, const real* A, int64_t asr, int64_t ask, const real* B,
                  int64_t bsk, int64_t bsn, bool accumulate, real* C, int64_t ldc, std::vector<uint16_t>& panels) {
  namespace kb = gemm_bf16_kernel;
  const size_t n = static_cast<size_t>((N + kb::kPanelCols - 1) / kb::kPanelCols * ((K + 1) / 2) * kb::kPanelCols * 2);
  panels.resize(n + 32);  // the kernel loads whole 64-byte panel vectors: align the start
  uint16_t* aligned = panels.data() + (64 - reinterpret_cast<uintptr_t>(panels.data()) % 64) % 64 / sizeof(uint16_t);
  kb::pack_panels(B, N, K, bsn, bsk, aligned);
  kb::run_blocked(M, N, K, A, asr, ask, aligned, nullptr, accumulate, C, ldc);
}

// The products of one pair in the precision the op recorded: Eigen's float32 products, or
// bf16 (autocast, AVX512-BF16) through the bf16 GEMM's loop.
struct PairProducts {
  bool bf16;
  std::vector<uint16_t> panels;  // bf16: op(B) of the current product

  explicit PairProducts(Precision p) : bf16(effective_precision(p) == Precision::BF16) {}

  // S (R, L) = q kᵀ, q (R, hd) and k (L, hd) rows `stride` apart.
  void scores(const real* q, const real* k, int64_t stride, int64_t R, int64_t L, int64_t hd, real* S) {
    if (bf16) return product_bf16(R, L, hd, q, stride, 1, k, 1, stride, false, S, L, panels);
    MBlock(S, R, L).noalias() = CView(q, R, hd, Strided(stride)) * CView(k, L, hd, Strided(stride)).transpose();
  }
  // o (R, hd) [+]= P · v with P (R, L) contiguous, v (L, hd) rows v_stride apart, o rows o_stride apart.
  void weighted(const real* P, int64_t R, int64_t L, const real* v, int64_t v_stride, int64_t hd, bool accumulate,
                real* o, int64_t o_stride) {
    if (bf16) return product_bf16(R, hd, L, P, L, 1, v, v_stride, 1, accumulate, o, o_stride, panels);
    MView out(o, R, hd, Strided(o_stride));
    if (accumulate) out.noalias() += CBlock(P, R, L) * CView(v, L, hd, Strided(v_stride));
    else out.noalias() = CBlock(P, R, L) * CView(v, L, hd, Strided(v_stride));
  }
  // o (L, hd) += Pᵀ · g with P (L, L) contiguous, g (L, hd) rows g_stride apart.
  void weighted_transposed(const real* P, int64_t L, const real* g, int64_t g_stride, int64_t hd, real* o,
                           int64_t o_stride) {
    if (bf16) return product_bf16(L, hd, L, P, 1, L, g, g_stride, 1, true, o, o_stride, panels);
    MView(o, L, hd, Strided(o_stride)).noalias() += CBlock(P, L, L).transpose() * CView(g, L, hd, Strided(g_stride));
  }
  // dP (L, L) = g vᵀ with g rows g_stride apart and v rows v_stride apart.
  void outer(const real* g, int64_t g_stride, const real* v, int64_t v_stride, int64_t L, int64_t hd, real* dP) {
    if (bf16) return product_bf16(L, L, hd, g, g_stride, 1, v, 1, v_stride, false, dP, L, panels);
    MBlock(dP, L, L).noalias() = CView(g, L, hd, Strided(g_stride)) * CView(v, L, hd, Strided(v_stride)).transpose();
  }
};

// P (R, L) = masked softmax(scale · q kᵀ) of one (batch, head) for the R query rows of q (rows
// `stride` apart), which are queries i0 … i0 + R − 1.
void probabilities(const AttentionLayout& s, PairProducts& products, const real* q, const real* k, int64_t R,
                   real* P, int64_t i0 = 0) {
  const int64_t L = s.len;
  products.scores(q, k, s.in_stride, R, L, s.head_dim, P);
  for (int64_t r = 0; r < R; ++r) {
    const int64_t i = i0 + r;
    const int64_t first = attention_first_key(i, s.window), last = attention_last_key(i, L, s.window);
    real* row = P + r * L;
    // The allowed keys as one vectorised segment (Eigen's exp is SIMD).
    Eigen::Map<Eigen::Array<real, Eigen::Dynamic, 1>> seg(row + first, last - first + 1);
    seg *= static_cast<real>(s.scale);
    seg = (seg - seg.maxCoeff()).exp();
    seg *= real(1) / seg.sum();
    for (int64_t j = 0; j < first; ++j) row[j] = 0;
    for (int64_t j = last + 1; j < L; ++j) row[j] = 0;
  }
}
}  // namespace

AttentionLayout AttentionLayout::packed(int64_t batch, int64_t len, int64_t heads, int64_t head_dim) {
  AttentionLayout s = shared(batch, len, heads, head_dim, 0);
  const int64_t C = heads * head_dim;
  s.in_stride = 3 * C;
  s.k_off = C;
  s.v_off = 2 * C;
  return s;
}

AttentionLayout AttentionLayout::shared(int64_t batch, int64_t len, int64_t heads, int64_t head_dim, int64_t window) {
  AttentionLayout s;
  s.batch = batch;
  s.len = len;
  s.heads = heads;
  s.head_dim = head_dim;
  s.in_stride = s.out_stride = heads * head_dim;
  s.window = window;
  s.scale = 1.0 / std::sqrt(static_cast<double>(head_dim));
  return s;
}

void attention_forward(const AttentionLayout& s, const real* in, const DropoutMask& mask, real* probs, real* out,
                       Precision precision) {
  const int64_t L = s.len, hd = s.head_dim, H = s.heads;
  parallel_for(s.batch * H, pair_cost(s), [&](int64_t p0, int64_t p1) {
    Mat dropped(L, L), keep(L, L), scratch(probs ? 0 : L, probs ? 0 : L);  // (L, L) each
    PairProducts products(precision);
    for (int64_t p = p0; p < p1; ++p) {
      const int64_t b = p / H, h = p % H;
      const real* base = in + b * L * s.in_stride + h * hd;
      real* P = probs ? probs + p * L * L : scratch.data();  // (L, L)
      probabilities(s, products, base + s.q_off, base + s.k_off, L, P);
      real* o = out + b * L * s.out_stride + h * hd;  // (L, hd) rows out_stride apart
      const real* weights = P;
      if (mask.active) {
        mask.fill(p * L * L, L * L, keep.data());
        dropped = CBlock(P, L, L).cwiseProduct(keep);
        weights = dropped.data();
      }
      products.weighted(weights, L, L, base + s.v_off, s.in_stride, hd, false, o, s.out_stride);
    }
  });
}

void attention_forward_rows(const AttentionLayout& s, const real* in, int64_t b, int64_t i0, int64_t i1,
                            real* scratch, real* out) {
  const int64_t L = s.len, hd = s.head_dim, R = i1 - i0;
  if (R <= 0) return;
  PairProducts products(Precision::Float32);
  for (int64_t h = 0; h < s.heads; ++h) {
    const real* base = in + b * L * s.in_stride + h * hd;
    probabilities(s, products, base + i0 * s.in_stride + s.q_off, base + s.k_off, R, scratch, i0);  // (R, L)
    products.weighted(scratch, R, L, base + s.v_off, s.in_stride, hd, false, out + (b * L + i0) * s.out_stride + h * hd,
                      s.out_stride);
  }
}

void attention_backward(const AttentionLayout& s, const real* in, const DropoutMask& mask,
                        const real* probs, const real* dout, real* din, Precision precision) {
  const int64_t L = s.len, hd = s.head_dim, H = s.heads;
  const real scale = static_cast<real>(s.scale);
  parallel_for(s.batch * H, 2 * pair_cost(s), [&](int64_t p0, int64_t p1) {
    Mat dP(L, L), dropped(L, L), dS(L, L), keep(L, L), scratch(probs ? 0 : L, probs ? 0 : L);  // (L, L) each
    PairProducts products(precision);
    for (int64_t p = p0; p < p1; ++p) {
      const int64_t b = p / H, h = p % H;
      const int64_t off = b * L * s.in_stride + h * hd;
      const real *q = in + off + s.q_off, *k = in + off + s.k_off, *v = in + off + s.v_off;  // (L, hd) each
      real *dq = din + off + s.q_off, *dk = din + off + s.k_off, *dv = din + off + s.v_off;
      const real* dO = dout + b * L * s.out_stride + h * hd;  // (L, hd) rows out_stride apart
      // This pair owns its head's columns of din: clear them, then accumulate q, k and v
      // (which may be the same columns).
      for (real* d : {dq, dk, dv}) MView(d, L, hd, Strided(s.in_stride)).setZero();
      if (!probs) probabilities(s, products, q, k, L, scratch.data());
      const real* P = probs ? probs + p * L * L : scratch.data();  // (L, L)
      // dP_drop = dO · Vᵀ;  dV += P_dropᵀ · dO
      products.outer(dO, s.out_stride, v, s.in_stride, L, hd, dP.data());
      const real* weights = P;
      if (mask.active) {
        mask.fill(p * L * L, L * L, keep.data());
        dropped = CBlock(P, L, L).cwiseProduct(keep);
        weights = dropped.data();
        dP = dP.cwiseProduct(keep);
      }
      products.weighted_transposed(weights, L, dO, s.out_stride, hd, dv, s.in_stride);
      // dS = P ⊙ (dP − rowsum(P ⊙ dP)) · scale
      for (int64_t i = 0; i < L; ++i) {
        const real* pr = P + i * L;
        const real* gr = dP.data() + i * L;
        real dot = 0;
        for (int64_t j = 0; j < L; ++j) dot += pr[j] * gr[j];
        real* sr = dS.data() + i * L;
        for (int64_t j = 0; j < L; ++j) sr[j] = pr[j] * (gr[j] - dot) * scale;
      }
      // scores = q kᵀ: dq += dS · k, dk += dSᵀ · q
      products.weighted(dS.data(), L, L, k, s.in_stride, hd, true, dq, s.in_stride);
      products.weighted_transposed(dS.data(), L, q, s.in_stride, hd, dk, s.in_stride);
    }
  });
}

void attention_forward_ref(const AttentionLayout& s, const real* in, const DropoutMask& mask, real* probs,
                           real* out) {
  const int64_t L = s.len, hd = s.head_dim, H = s.heads;
  std::vector<double> row(L);
  for (int64_t b = 0; b < s.batch; ++b)
    for (int64_t h = 0; h < H; ++h) {
      const int64_t p = b * H + h;
      auto at = [&](int64_t i, int64_t off, int64_t c) { return in[(b * L + i) * s.in_stride + off + h * hd + c]; };
      for (int64_t i = 0; i < L; ++i) {
        double mx = -DBL_MAX;
        for (int64_t j = 0; j < L; ++j) {
          double dot = 0;
          for (int64_t c = 0; c < hd; ++c) dot += double(at(i, s.q_off, c)) * at(j, s.k_off, c);
          const bool allowed = s.window <= 0 || (j <= i && j / s.window >= i / s.window - 1);
          row[j] = dot * s.scale + (allowed ? 0.0 : -double(FLT_MAX));
          mx = std::max(mx, row[j]);
        }
        double sum = 0;
        for (int64_t j = 0; j < L; ++j) sum += (row[j] = std::exp(row[j] - mx));
        for (int64_t j = 0; j < L; ++j) probs[(p * L + i) * L + j] = static_cast<real>(row[j] / sum);
        for (int64_t c = 0; c < hd; ++c) {
          double acc = 0;
          for (int64_t j = 0; j < L; ++j) {
            const double pd = row[j] / sum * (mask.keep((p * L + i) * L + j) ? mask.scale : 0.0);
            acc += pd * at(j, s.v_off, c);
          }
          out[(b * L + i) * s.out_stride + h * hd + c] = static_cast<real>(acc);
        }
      }
    }
}

void attention_backward_ref(const AttentionLayout& s, const real* in, const DropoutMask& mask,
                            const real* probs, const real* dout, real* din) {
  const int64_t L = s.len, hd = s.head_dim, H = s.heads;
  std::vector<double> dp(L), ds(L);
  std::fill(din, din + s.batch * L * s.in_stride, real(0));
  for (int64_t b = 0; b < s.batch; ++b)
    for (int64_t h = 0; h < H; ++h) {
      const int64_t p = b * H + h;
      auto idx = [&](int64_t i, int64_t off, int64_t c) { return (b * L + i) * s.in_stride + off + h * hd + c; };
      auto g = [&](int64_t i, int64_t c) { return double(dout[(b * L + i) * s.out_stride + h * hd + c]); };
      for (int64_t i = 0; i < L; ++i) {
        const real* P = probs + (p * L + i) * L;
        double dot = 0;
        for (int64_t j = 0; j < L; ++j) {
          const double kj = mask.keep((p * L + i) * L + j) ? double(mask.scale) : 0.0;
          double acc = 0;
          for (int64_t c = 0; c < hd; ++c) {
            acc += g(i, c) * in[idx(j, s.v_off, c)];
            din[idx(j, s.v_off, c)] += static_cast<real>(P[j] * kj * g(i, c));
          }
          dp[j] = acc * kj;
          dot += P[j] * dp[j];
        }
        for (int64_t j = 0; j < L; ++j) ds[j] = P[j] * (dp[j] - dot) * s.scale;
        for (int64_t j = 0; j < L; ++j)
          for (int64_t c = 0; c < hd; ++c) {
            din[idx(i, s.q_off, c)] += static_cast<real>(ds[j] * in[idx(j, s.k_off, c)]);
            din[idx(j, s.k_off, c)] += static_cast<real>(ds[j] * in[idx(i, s.q_off, c)]);
          }
      }
    }
}

DG_NAMESPACE_END
