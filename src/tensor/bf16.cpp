#include "tensor/bf16.hpp"

#include <cstdlib>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

const char* precision_name(Precision p) { return p == Precision::BF16 ? "bf16" : "float32"; }

Precision parse_precision(const std::string& text, const std::string& what) {
  if (text == "float32" || text == "fp32" || text == "f32") return Precision::Float32;
  if (text == "bf16" || text == "bfloat16") return Precision::BF16;
  DG_FAIL(what, ": unknown precision '", text, "' (expected float32 or bf16)");
}

namespace {
bool detect_bf16() {
#if defined(DG_REAL_DOUBLE) || !(defined(__x86_64__) || defined(__i386__))
  return false;
#else
  const char* off = std::getenv("DG_NO_BF16");
  if (off && *off && std::string(off) != "0") return false;
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512bf16");
#endif
}
}  // namespace

bool bf16_supported() {
  static const bool supported = detect_bf16();
  return supported;
}

Precision effective_precision(Precision requested) {
  return requested == Precision::BF16 && bf16_supported() ? Precision::BF16 : Precision::Float32;
}

std::string precision_fallback_note(Precision requested) {
  if (effective_precision(requested) == requested) return "";
#ifdef DG_REAL_DOUBLE
  return "bf16 requested but this is the float64 build: fell back to float64";
#else
  const char* off = std::getenv("DG_NO_BF16");
  const bool disabled = off && *off && std::string(off) != "0";
  return std::string("bf16 requested but ") +
         (disabled ? "DG_NO_BF16 is set" : "this CPU has no AVX512-BF16 (VDPBF16PS)") + ": fell back to float32";
#endif
}

DG_NAMESPACE_END
