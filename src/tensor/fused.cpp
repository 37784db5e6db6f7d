#include "tensor/fused.hpp"

#include <vector>

#include "tensor/layernorm.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

void add_dropout_layernorm_forward(const real* x, const real* a, const DropoutMask& mask, const real* weight,
                                   const real* bias, real* sum, real* y, real* mean, real* rstd, int64_t rows,
                                   int64_t C, double eps) {
  parallel_for(rows, 2 * C, [&](int64_t r0, int64_t r1) {
    std::vector<real> m(C);  // (C,) one row's mask
    for (int64_t r = r0; r < r1; ++r) {
      const real* xr = x + r * C;
      const real* ar = a + r * C;
      real* sr = sum + r * C;
      if (mask.active) {
        mask.fill(r * C, C, m.data());
        for (int64_t c = 0; c < C; ++c) sr[c] = xr[c] + ar[c] * m[c];
      } else {
        for (int64_t c = 0; c < C; ++c) sr[c] = xr[c] + ar[c];
      }
    }
  });
  layernorm_forward(sum, weight, bias, y, mean, rstd, rows, C, eps);
}

void add_dropout_layernorm_backward(const real* sum, const DropoutMask& mask, const real* weight, const real* mean,
                                    const real* rstd, const real* dy, real* dsum, real* da, real* dweight,
                                    real* dbias, int64_t rows, int64_t C) {
  layernorm_backward(sum, weight, mean, rstd, dy, dsum, dweight, dbias, rows, C);
  if (!da) return;
  parallel_for(rows, 2 * C, [&](int64_t r0, int64_t r1) {
    std::vector<real> m(C);
    for (int64_t r = r0; r < r1; ++r) {
      mask.fill(r * C, C, m.data());
      for (int64_t c = 0; c < C; ++c) da[r * C + c] = dsum[r * C + c] * m[c];
    }
  });
}

void add_dropout_layernorm_forward_ref(const real* x, const real* a, const DropoutMask& mask, const real* weight,
                                       const real* bias, real* y, int64_t rows, int64_t C, double eps) {
  std::vector<real> s(rows * C);  // (rows, C)
  for (int64_t i = 0; i < rows * C; ++i) s[i] = x[i] + a[i] * (mask.keep(i) ? mask.scale : real(0));
  layernorm_forward_ref(s.data(), weight, bias, y, rows, C, eps);
}

DG_NAMESPACE_END
