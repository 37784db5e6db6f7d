// The micro-kernel's variants (gemm_tile.hpp): one source, tile_body(), inlined into a function
// per instruction set whose target attribute decides the vector width the compiler emits.
#include "tensor/gemm_tile.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

DG_NAMESPACE_BEGIN
namespace gemm_tile {
namespace {
using packed_gemm::kPanelCols;

// Vectors of VB bytes: Vec aligned, VecU at any address. Spelled out per width: GCC 12 drops
// a vector_size that depends on a template parameter.
template <int VB>
struct Vectors;
template <>
struct Vectors<16> {
  typedef real Vec __attribute__((vector_size(16)));
  typedef real VecU __attribute__((vector_size(16), aligned(alignof(real))));
};
template <>
struct Vectors<32> {
  typedef real Vec __attribute__((vector_size(32)));
  typedef real VecU __attribute__((vector_size(32), aligned(alignof(real))));
};
template <>
struct Vectors<64> {
  typedef real Vec __attribute__((vector_size(64)));
  typedef real VecU __attribute__((vector_size(64), aligned(alignof(real))));
};

// R rows × up to 2·(VB / sizeof(real)) columns, two vectors of VB bytes per row: the tile of
// gemm_tile.hpp over one pass of a panel's columns (all of them at VB = 64).
template <int R, int VB>
__attribute__((always_inline)) inline void pass(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B,
                                                int64_t ldb, const real* init, bool accumulate, real* C, int64_t ldc,
                                                int cols) {
  constexpr int kLanes = VB / static_cast<int>(sizeof(real)), kCols = 2 * kLanes;
  using Vec = typename Vectors<VB>::Vec;
  using VecU = typename Vectors<VB>::VecU;
  static_assert(sizeof(Vec) == VB && alignof(VecU) == alignof(real));
  Vec lo[R], hi[R];
  const Vec i0 = *reinterpret_cast<const Vec*>(init), i1 = *reinterpret_cast<const Vec*>(init + kLanes);
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    lo[r] = i0;
    hi[r] = i1;
  }
  if (accumulate && cols == kCols) {
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      lo[r] += *reinterpret_cast<const VecU*>(C + r * ldc);
      hi[r] += *reinterpret_cast<const VecU*>(C + r * ldc + kLanes);
    }
  } else if (accumulate) {  // a partial panel: never read past the row's last column
    for (int r = 0; r < R; ++r) {
      alignas(64) real c[kCols] = {};
      std::memcpy(c, C + r * ldc, sizeof(real) * cols);
      lo[r] += *reinterpret_cast<const Vec*>(c);
      hi[r] += *reinterpret_cast<const Vec*>(c + kLanes);
    }
  }
  for (int64_t k = 0; k < K; ++k) {
    const real* b = B + k * ldb;
    const Vec p0 = *reinterpret_cast<const VecU*>(b), p1 = *reinterpret_cast<const VecU*>(b + kLanes);
    const real* a = A + k * sk;
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      const real x = a[r * sr];
      lo[r] += x * p0;
      hi[r] += x * p1;
    }
  }
  if (cols == kCols) {
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      *reinterpret_cast<VecU*>(C + r * ldc) = lo[r];
      *reinterpret_cast<VecU*>(C + r * ldc + kLanes) = hi[r];
    }
  } else {
    for (int r = 0; r < R; ++r) {
      alignas(64) real out[kCols];
      std::memcpy(out, &lo[r], sizeof(Vec));
      std::memcpy(out + kLanes, &hi[r], sizeof(Vec));
      std::memcpy(C + r * ldc, out, sizeof(real) * cols);
    }
  }
}

// The whole panel: kPanelCols / (2 vectors) passes, each over its columns of B, init and C.
template <int R, int VB>
__attribute__((always_inline)) inline void tile_body(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B,
                                                     int64_t ldb, const real* init, bool accumulate, real* C,
                                                     int64_t ldc, int cols) {
  constexpr int kCols = 2 * VB / static_cast<int>(sizeof(real));
  static_assert(kPanelCols % kCols == 0, "a pass covers a whole fraction of the panel");
  for (int j0 = 0; j0 < cols; j0 += kCols)
    pass<R, VB>(K, A, sr, sk, B + j0, ldb, init + j0, accumulate, C + j0, ldc, std::min(kCols, cols - j0));
}

// The build's own target: the widest vectors it enables, the registers they come with.
#if defined(__AVX512F__)
constexpr int kGenericBytes = 64, kGenericRows = 12;  // 24 accumulators + 2 panel vectors + 1 broadcast of 32
#elif defined(__AVX__)
constexpr int kGenericBytes = 32, kGenericRows = 6;  // 12 accumulators + 3 of 16
#else
constexpr int kGenericBytes = 16, kGenericRows = 6;
#endif

template <int R>
void tile_generic(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B, int64_t ldb, const real* init,
                  bool accumulate, real* C, int64_t ldc, int cols) {
  tile_body<R, kGenericBytes>(K, A, sr, sk, B, ldb, init, accumulate, C, ldc, cols);
}

#if defined(__x86_64__)
template <int R>
DG_TARGET_AVX2 void tile_avx2(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B, int64_t ldb,
                              const real* init, bool accumulate, real* C, int64_t ldc, int cols) {
  tile_body<R, 32>(K, A, sr, sk, B, ldb, init, accumulate, C, ldc, cols);
}

template <int R>
DG_TARGET_AVX512 void tile_avx512(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B, int64_t ldb,
                                  const real* init, bool accumulate, real* C, int64_t ldc, int cols) {
  tile_body<R, 64>(K, A, sr, sk, B, ldb, init, accumulate, C, ldc, cols);
}
#endif

// Kernel{rows, {tile<1>, ..., tile<rows>}}; the table's entries past `rows` stay null.
template <int... R>
constexpr Kernel generic_kernel(std::integer_sequence<int, R...>) {
  return {sizeof...(R), {&tile_generic<R + 1>...}};
}
#if defined(__x86_64__)
template <int... R>
constexpr Kernel avx2_kernel(std::integer_sequence<int, R...>) {
  return {sizeof...(R), {&tile_avx2<R + 1>...}};
}
template <int... R>
constexpr Kernel avx512_kernel(std::integer_sequence<int, R...>) {
  return {sizeof...(R), {&tile_avx512<R + 1>...}};
}
#endif
}  // namespace

const Kernel& kernel(Isa isa) {
  static constexpr Kernel generic = generic_kernel(std::make_integer_sequence<int, kGenericRows>{});
#if defined(__x86_64__)
  static constexpr Kernel avx2 = avx2_kernel(std::make_integer_sequence<int, 6>{});      // 16 registers
  static constexpr Kernel avx512 = avx512_kernel(std::make_integer_sequence<int, 12>{});  // 32 registers
  if (isa == Isa::AVX512) return avx512;
  if (isa == Isa::AVX2) return avx2;
#endif
  return generic;
}

}  // namespace gemm_tile
DG_NAMESPACE_END
