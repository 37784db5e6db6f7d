#include "tensor/layernorm.hpp"

#include <cmath>
#include <vector>

#include "tensor/lane_sum.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

void layernorm_forward(const real* x, const real* weight, const real* bias, real* y, real* mean, real* rstd,
                       int64_t rows, int64_t C, double eps) {
  parallel_for(rows, 6 * C, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const real* xr = x + r * C;
      // Both sums over 8 lanes (tensor/lane_sum.hpp): not the sequential order, within double rounding.
      const double m = lane_sum(xr, C) / C;
      const double v = lane_sum(xr, C, [m](double u) { return (u - m) * (u - m); }) / C;
      const double rs = 1.0 / std::sqrt(v + eps);
      real* yr = y + r * C;
      const real mf = static_cast<real>(m), rf = static_cast<real>(rs);
      for (int64_t c = 0; c < C; ++c) yr[c] = (xr[c] - mf) * rf * weight[c] + bias[c];
      if (mean) mean[r] = mf;
      if (rstd) rstd[r] = rf;
    }
  });
}

void layernorm_backward(const real* x, const real* weight, const real* mean, const real* rstd, const real* dy,
                        real* dx, real* dweight, real* dbias, int64_t rows, int64_t C) {
  // dx: per row.  x̂ = (x − mean)·rstd,  g = dy·w
  //   dx = rstd · (g − mean(g) − x̂ · mean(g ⊙ x̂))
  parallel_for(rows, 8 * C, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const real* xr = x + r * C;
      const real* gr = dy + r * C;
      const real m = mean[r], rs = rstd[r];
      // In order, one running sum each: 8 lanes (tensor/lane_sum.hpp) took a third less time here
      // but changed the bits of every float32 training run, and with them the quick start's model
      // (its emotion accuracy 86% -> 69-75% at three sampling seeds, speech r 0.53 -> 0.56): not
      // worth 12 ms of a 1.9 s DSG step while the published figures come from this order.
      double sg = 0, sgx = 0;
      for (int64_t c = 0; c < C; ++c) {
        const double g = static_cast<double>(gr[c]) * weight[c];
        sg += g;
        sgx += g * (xr[c] - m) * rs;
      }
      const real mg = static_cast<real>(sg / C), mgx = static_cast<real>(sgx / C);
      real* dr = dx + r * C;
      for (int64_t c = 0; c < C; ++c) {
        const real xh = (xr[c] - m) * rs;
        dr[c] = rs * (gr[c] * weight[c] - mg - xh * mgx);
      }
    }
  });
  // dweight, dbias: column sums, in double, split over columns (no reduction across threads).
  if (dweight || dbias) {
    parallel_for(C, 4 * rows, [&](int64_t c0, int64_t c1) {
      std::vector<double> dw(c1 - c0, 0.0), db(c1 - c0, 0.0);
      for (int64_t r = 0; r < rows; ++r) {
        const real* xr = x + r * C;
        const real* gr = dy + r * C;
        const real m = mean[r], rs = rstd[r];
        for (int64_t c = c0; c < c1; ++c) {
          dw[c - c0] += static_cast<double>(gr[c]) * (xr[c] - m) * rs;
          db[c - c0] += gr[c];
        }
      }
      for (int64_t c = c0; c < c1; ++c) {
        if (dweight) dweight[c] = static_cast<real>(dw[c - c0]);
        if (dbias) dbias[c] = static_cast<real>(db[c - c0]);
      }
    });
  }
}

void layernorm_forward_ref(const real* x, const real* weight, const real* bias, real* y, int64_t rows, int64_t C,
                           double eps) {
  for (int64_t r = 0; r < rows; ++r) {
    double m = 0, v = 0;
    for (int64_t c = 0; c < C; ++c) m += x[r * C + c];
    m /= C;
    for (int64_t c = 0; c < C; ++c) v += (x[r * C + c] - m) * (x[r * C + c] - m);
    v /= C;
    for (int64_t c = 0; c < C; ++c)
      y[r * C + c] = static_cast<real>((x[r * C + c] - m) / std::sqrt(v + eps) * weight[c] + bias[c]);
  }
}

DG_NAMESPACE_END
