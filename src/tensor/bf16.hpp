// bfloat16: the top 16 bits of a float32 (sign, 8 exponent bits, 7 mantissa bits), and the
// choice of precision for the big products.
//
// Conversion rounds to nearest, ties to even (what VCVTNEPS2BF16 and PyTorch's bf16 do); NaN
// stays a quiet NaN of the same sign, and values past bf16's largest finite round to ±inf. A
// product of two bf16 values is exact in float32 (8 × 8 significant bits), so a bf16 GEMM that
// accumulates in float32 differs from float32 arithmetic on the rounded inputs only in its
// summation order.
//
// Precision::BF16 is honoured only where the CPU has AVX512-BF16 (VDPBF16PS); elsewhere
// effective_precision() falls back to Float32, so one binary runs everywhere.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

inline uint16_t bf16_bits(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((u >> 16) | 0x40u);  // NaN: quiet
  u += 0x7fffu + ((u >> 16) & 1u);  // round half to even; a carry into the exponent is correct
  return static_cast<uint16_t>(u >> 16);
}

inline float bf16_value(uint16_t b) {
  const uint32_t u = static_cast<uint32_t>(b) << 16;
  float x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// x rounded to the nearest bf16, as a float.
inline float round_to_bf16(float x) { return bf16_value(bf16_bits(x)); }

enum class Precision { Float32, BF16 };

// "float32" | "bf16"
const char* precision_name(Precision p);
// Parses "float32" / "bf16" (also "fp32", "f32"); anything else is a dg::Error naming `what`
// (the option or key) and the accepted values.
Precision parse_precision(const std::string& text, const std::string& what);

// The CPU runs VDPBF16PS (AVX512-BF16 with AVX512F/BW) and the environment does not disable it
// (DG_NO_BF16=1 forces the float32 fallback, to test it on a BF16 CPU). Always false in the
// real = double build. Read once.
bool bf16_supported();
// BF16 where supported, else Float32.
Precision effective_precision(Precision requested);
// "" when `requested` is honoured, else a one-line note that the run fell back to float32.
std::string precision_fallback_note(Precision requested);

DG_NAMESPACE_END
