#include "tensor/cpu_isa.hpp"

#include <cstdlib>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::AVX2: return "avx2";
    case Isa::AVX512: return "avx512";
    default: return "generic";
  }
}

Isa parse_isa(const std::string& text, const std::string& what) {
  if (text == "generic") return Isa::Generic;
  if (text == "avx2") return Isa::AVX2;
  if (text == "avx512") return Isa::AVX512;
  DG_FAIL(what, ": unknown instruction set '", text, "' (expected generic, avx2 or avx512)");
}

bool isa_available(Isa isa) {
#if defined(__x86_64__)
  switch (isa) {
    // The features of DG_TARGET_AVX2 / DG_TARGET_AVX512 (cpu_isa.hpp), named one by one: clang 14
    // (the fuzz build) does not know the "x86-64-v3"/"-v4" level names.
    case Isa::AVX2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
             __builtin_cpu_supports("bmi2");
    case Isa::AVX512:
      return isa_available(Isa::AVX2) && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
    default: return true;
  }
#else
  return isa == Isa::Generic;
#endif
}

std::vector<Isa> available_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::Generic, Isa::AVX2, Isa::AVX512})
    if (isa_available(isa)) out.push_back(isa);
  return out;
}

namespace {
Isa choose_isa() {
  const char* forced = std::getenv("DG_FORCE_ISA");
  if (forced && *forced) {
    const Isa isa = parse_isa(forced, "DG_FORCE_ISA");
    DG_CHECK(isa_available(isa), "DG_FORCE_ISA=", forced, ": this CPU cannot run the ", forced, " kernels");
    return isa;
  }
  return available_isas().back();
}
}  // namespace

Isa active_isa() {
  static const Isa isa = choose_isa();
  return isa;
}

DG_NAMESPACE_END
