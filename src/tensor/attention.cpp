#include "tensor/attention.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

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

// P (R, L) = masked softmax(scale · q kᵀ) of one (batch, head) for the R query rows of q,
// which are queries i0 … i0 + R − 1.
void probabilities(const AttentionLayout& s, const CView& q, const CView& k, MBlock& P, int64_t i0 = 0) {
  const int64_t L = s.len;
  P.noalias() = q * k.transpose();
  for (int64_t r = 0; r < P.rows(); ++r) {
    const int64_t i = i0 + r;
    const int64_t first = attention_first_key(i, s.window), last = attention_last_key(i, L, s.window);
    real* row = P.data() + r * L;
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

void attention_forward(const AttentionLayout& s, const real* in, const DropoutMask& mask, real* probs,
                       real* out) {
  const int64_t L = s.len, hd = s.head_dim, H = s.heads;
  parallel_for(s.batch * H, pair_cost(s), [&](int64_t p0, int64_t p1) {
    Mat dropped(L, L), keep(L, L), scratch(probs ? 0 : L, probs ? 0 : L);  // (L, L) each
    for (int64_t p = p0; p < p1; ++p) {
      const int64_t b = p / H, h = p % H;
      const real* base = in + b * L * s.in_stride + h * hd;
      CView q(base + s.q_off, L, hd, Strided(s.in_stride));  // (L, hd)
      CView k(base + s.k_off, L, hd, Strided(s.in_stride));
      CView v(base + s.v_off, L, hd, Strided(s.in_stride));
      MBlock P(probs ? probs + p * L * L : scratch.data(), L, L);  // (L, L)
      probabilities(s, q, k, P);
      MView o(out + b * L * s.out_stride + h * hd, L, hd, Strided(s.out_stride));  // (L, hd)
      if (mask.active) {
        mask.fill(p * L * L, L * L, keep.data());
        dropped = P.cwiseProduct(keep);
        o.noalias() = dropped * v;
      } else {
        o.noalias() = P * v;
      }
    }
  });
}

void attention_forward_rows(const AttentionLayout& s, const real* in, int64_t b, int64_t i0, int64_t i1,
                            real* scratch, real* out) {
  const int64_t L = s.len, hd = s.head_dim, R = i1 - i0;
  if (R <= 0) return;
  for (int64_t h = 0; h < s.heads; ++h) {
    const real* base = in + b * L * s.in_stride + h * hd;
    CView q(base + i0 * s.in_stride + s.q_off, R, hd, Strided(s.in_stride));  // (R, hd)
    CView k(base + s.k_off, L, hd, Strided(s.in_stride));                   // (L, hd)
    CView v(base + s.v_off, L, hd, Strided(s.in_stride));
    MBlock P(scratch, R, L);  // (R, L)
    probabilities(s, q, k, P, i0);
    MView o(out + (b * L + i0) * s.out_stride + h * hd, R, hd, Strided(s.out_stride));  // (R, hd)
    o.noalias() = P * v;
  }
}

void attention_backward(const AttentionLayout& s, const real* in, const DropoutMask& mask,
                        const real* probs, const real* dout, real* din) {
  const int64_t L = s.len, hd = s.head_dim, H = s.heads;
  const real scale = static_cast<real>(s.scale);
  parallel_for(s.batch * H, 2 * pair_cost(s), [&](int64_t p0, int64_t p1) {
    Mat dP(L, L), dropped(L, L), dS(L, L), keep(L, L), scratch(probs ? 0 : L, probs ? 0 : L);  // (L, L) each
    for (int64_t p = p0; p < p1; ++p) {
      const int64_t b = p / H, h = p % H;
      const int64_t off = b * L * s.in_stride + h * hd;
      CView q(in + off + s.q_off, L, hd, Strided(s.in_stride));  // (L, hd)
      CView k(in + off + s.k_off, L, hd, Strided(s.in_stride));
      CView v(in + off + s.v_off, L, hd, Strided(s.in_stride));
      MView dq(din + off + s.q_off, L, hd, Strided(s.in_stride));
      MView dk(din + off + s.k_off, L, hd, Strided(s.in_stride));
      MView dv(din + off + s.v_off, L, hd, Strided(s.in_stride));
      CView dO(dout + b * L * s.out_stride + h * hd, L, hd, Strided(s.out_stride));
      // This pair owns its head's columns of din: clear them, then accumulate q, k and v
      // (which may be the same columns).
      dq.setZero();
      dk.setZero();
      dv.setZero();
      if (!probs) {
        MBlock recomputed(scratch.data(), L, L);
        probabilities(s, q, k, recomputed);
      }
      CBlock P(probs ? probs + p * L * L : scratch.data(), L, L);
      // dP_drop = dO · Vᵀ;  dV += P_dropᵀ · dO
      dP.noalias() = dO * v.transpose();
      if (mask.active) {
        mask.fill(p * L * L, L * L, keep.data());
        dropped = P.cwiseProduct(keep);
        dv.noalias() += dropped.transpose() * dO;
        dP = dP.cwiseProduct(keep);
      } else {
        dv.noalias() += P.transpose() * dO;
      }
      // dS = P ⊙ (dP − rowsum(P ⊙ dP)) · scale
      for (int64_t i = 0; i < L; ++i) {
        const real* pr = P.data() + i * L;
        const real* gr = dP.data() + i * L;
        real dot = 0;
        for (int64_t j = 0; j < L; ++j) dot += pr[j] * gr[j];
        real* sr = dS.data() + i * L;
        for (int64_t j = 0; j < L; ++j) sr[j] = pr[j] * (gr[j] - dot) * scale;
      }
      // scores = q kᵀ: dq += dS · k, dk += dSᵀ · q
      dq.noalias() += dS * k;
      dk.noalias() += dS.transpose() * q;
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
