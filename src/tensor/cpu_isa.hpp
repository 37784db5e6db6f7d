// The instruction sets that the hand-vectorised kernels (the float32 GEMM tiles, the dropout
// masks) are compiled for, whatever the build's flags, and the one this process runs.
//
// Each kernel has a variant per Isa, compiled by target attributes on its own functions (never
// on shared inline code, so no AVX-512 copy of a library function can reach an older CPU), and
// the best one the CPU has is chosen once, at run time. So a portable build (DG_NATIVE=OFF)
// runs AVX-512 or AVX2 code where the CPU has it, and a native build runs the same kernels.
//   Generic  the build's own target (SSE2 in a portable x86-64 build, everything in a native one)
//   AVX2     x86-64-v3: AVX2, FMA, BMI2 (Haswell, Zen 1 and later)
//   AVX512   x86-64-v4: AVX-512 F, BW, DQ, VL (Skylake-X, Zen 4 and later)
// DG_FORCE_ISA=generic|avx2|avx512 picks one (tests, comparisons); forcing one the CPU lacks is
// an error, not a crash.
#pragma once
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

enum class Isa { Generic, AVX2, AVX512 };

// On a kernel variant's own functions (x86-64 only). The features are added to the build's,
// never replacing them, so a native build's intrinsics still inline into them.
#define DG_TARGET_AVX2 __attribute__((target("avx2,fma,bmi,bmi2")))
#define DG_TARGET_AVX512 __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi,bmi2")))

const char* isa_name(Isa isa);
// Whether this CPU (and this build: x86-64 only) can run `isa`'s variants.
bool isa_available(Isa isa);
// Every variant this CPU runs, Generic first.
std::vector<Isa> available_isas();
// The variant the kernels use: DG_FORCE_ISA if set, else the best available. Read once.
Isa active_isa();
// Parses generic | avx2 | avx512; `what` names the option or variable in the error.
Isa parse_isa(const std::string& text, const std::string& what);

DG_NAMESPACE_END
