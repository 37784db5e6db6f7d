#include "tensor/rotary.hpp"

#include <cmath>

#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
double inv_freq(int64_t k, int64_t head_dim) {
  return std::pow(10000.0, -2.0 * static_cast<double>(k) / static_cast<double>(head_dim));
}
}  // namespace

RotaryTable make_rotary_table(int64_t len, int64_t head_dim, int64_t pos0) {
  DG_CHECK(head_dim % 2 == 0, "rotary encoding needs an even head width, got ", head_dim);
  RotaryTable t;
  t.len = len;
  t.half = head_dim / 2;
  t.cos.resize(len * t.half);  // (L, hd/2)
  t.sin.resize(len * t.half);
  for (int64_t l = 0; l < len; ++l)
    for (int64_t k = 0; k < t.half; ++k) {
      const double f = static_cast<double>(pos0 + l) * inv_freq(k, head_dim);
      t.cos[l * t.half + k] = static_cast<real>(std::cos(f));
      t.sin[l * t.half + k] = static_cast<real>(std::sin(f));
    }
  return t;
}

void rotary_apply(const RotaryTable& table, const real* x, real* y, int64_t batch, int64_t heads, bool inverse) {
  const int64_t L = table.len, half = table.half, hd = 2 * half, C = heads * hd;
  const real sign = inverse ? real(-1) : real(1);
  parallel_for(batch * L, C * 4, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const real* cs = table.cos.data() + (r % L) * half;  // (hd/2,)
      const real* sn = table.sin.data() + (r % L) * half;
      for (int64_t h = 0; h < heads; ++h) {
        const real* u = x + r * C + h * hd;  // (hd,)
        real* v = y + r * C + h * hd;
        for (int64_t k = 0; k < half; ++k) {
          const real u1 = u[k], u2 = u[k + half], c = cs[k], s = sign * sn[k];
          v[k] = u1 * c - u2 * s;
          v[k + half] = u2 * c + u1 * s;
        }
      }
    }
  });
}

void rotary_apply_ref(const real* x, real* y, int64_t batch, int64_t len, int64_t heads, int64_t head_dim,
                      int64_t pos0, bool inverse) {
  const int64_t half = head_dim / 2, C = heads * head_dim;
  for (int64_t b = 0; b < batch; ++b)
    for (int64_t l = 0; l < len; ++l)
      for (int64_t h = 0; h < heads; ++h)
        for (int64_t k = 0; k < half; ++k) {
          const double f = (inverse ? -1.0 : 1.0) * static_cast<double>(pos0 + l) * inv_freq(k, head_dim);
          const int64_t i1 = (b * len + l) * C + h * head_dim + k, i2 = i1 + half;
          const double u1 = x[i1], u2 = x[i2];
          y[i1] = static_cast<real>(u1 * std::cos(f) - u2 * std::sin(f));
          y[i2] = static_cast<real>(u2 * std::cos(f) + u1 * std::sin(f));
        }
}

DG_NAMESPACE_END
