// The bf16 GEMM (gemm_bf16.hpp): conversion, the kernel against a naive product on bf16-rounded
// inputs and against float32, edge tiles, packed weights, and thread invariance.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>
#include <vector>

#include "common/random_tensor.hpp"
#include "common/skip_bf16.hpp"
#include "common/tensor_compare.hpp"
#include "tensor/activations.hpp"
#include "tensor/bf16.hpp"
#include "tensor/gemm.hpp"
#include "tensor/gemm_bf16.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/reduce.hpp"
#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"
#include "tensor/threads.hpp"

using namespace dg;
using dgtest::random_normal;

namespace {
float from_bits(uint32_t u) {
  float x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// Σ_k |op(A)[i][k]·op(B)[k][j]| over bf16-rounded inputs, (M, N): the scale of each element's
// rounding error.
std::vector<double> abs_products(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const Tensor& A, const Tensor& B) {
  std::vector<double> s(static_cast<size_t>(M * N), 0.0);
  for (int64_t i = 0; i < M; ++i)
    for (int64_t j = 0; j < N; ++j)
      for (int64_t k = 0; k < K; ++k)
        s[i * N + j] += std::abs(double(round_to_bf16(ta ? A[k * M + i] : A[i * K + k])) *
                                 round_to_bf16(tb ? B[j * K + k] : B[k * N + j]));
  return s;
}

// Integers in [-3, 3]: exact in bf16, and every partial sum of their products is exact in float32.
Tensor small_integers(const Shape& shape, uint64_t seed) {
  Tensor t = dgtest::random_uniform(shape, seed, -3.5, 3.5);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = std::round(t[i]);
  return t;
}

constexpr double kUnit = 1.0 / (1 << 24);  // float32 unit roundoff
}  // namespace

TEST_CASE("bf16: conversion rounds to nearest even, keeps NaN, overflows to infinity") {
  CHECK(bf16_bits(1.0f) == 0x3f80);
  CHECK(bf16_bits(from_bits(0x3f808000)) == 0x3f80);  // tie, even below: down
  CHECK(bf16_bits(from_bits(0x3f818000)) == 0x3f82);  // tie, odd below: up
  CHECK(bf16_bits(from_bits(0x3f808001)) == 0x3f81);  // past the tie: up
  CHECK(bf16_bits(from_bits(0x3f807fff)) == 0x3f80);  // below the tie: down
  CHECK(bf16_bits(-2.0f) == 0xc000);
  CHECK(bf16_bits(from_bits(0x3fffffff)) == 0x4000);  // carry into the exponent
  CHECK(bf16_bits(std::numeric_limits<float>::max()) == 0x7f80);  // +inf
  CHECK(bf16_bits(-std::numeric_limits<float>::infinity()) == 0xff80);
  CHECK(bf16_bits(from_bits(0x00018000)) == 0x0002);  // denormal tie, odd below: up
  CHECK(bf16_bits(from_bits(0x80008000)) == 0x8000);  // denormal tie to -0
  const uint16_t nan = bf16_bits(from_bits(0x7f800001));  // a signalling NaN whose payload is below bf16's bits
  CHECK(std::isnan(bf16_value(nan)));
  CHECK((nan & 0x0040) != 0);  // quiet
  CHECK(std::isnan(round_to_bf16(-std::numeric_limits<float>::quiet_NaN())));
  CHECK(round_to_bf16(0.1f) == 0.10009765625f);
  CHECK(bf16_value(0x3f80) == 1.0f);
}

TEST_CASE("bf16: the vectorised conversion equals bf16_bits on every kind of value") {
  SKIP_WITHOUT_BF16();
  // Random bit patterns (NaNs, infinities, denormals among them) and the ties around 1.
  const int64_t n = 4099;  // a masked tail
  std::vector<float> x(n);
  Generator g(7);
  for (int64_t i = 0; i < n; ++i) {
    const uint32_t u = static_cast<uint32_t>(g.next_below(1u << 31)) * 2u + static_cast<uint32_t>(g.next_below(2));
    x[i] = from_bits(i % 3 == 0 ? (0x3f800000u | (u & 0xffffu)) : u);
  }
  std::vector<uint16_t> out(n, 0x1234);
  gemm_bf16_kernel::to_bf16(x.data(), out.data(), n);
  int64_t wrong = 0;
  for (int64_t i = 0; i < n; ++i) wrong += out[i] != bf16_bits(x[i]);
  CHECK(wrong == 0);
}

TEST_CASE("bf16 gemm: exact on integer inputs, every layout, edge tiles and partial panels") {
  SKIP_WITHOUT_BF16();
  using gemm_bf16_kernel::kPanelCols;
  using gemm_bf16_kernel::kTileRows;
  // M below, at and past a tile; N below, at and past a panel; K odd and even, down to 1, past a
  // depth block.
  const std::tuple<int, int, int> shapes[] = {{1, 1, 1},
                                              {kTileRows - 1, kPanelCols + 3, 7},
                                              {kTileRows, kPanelCols, 6},
                                              {kTileRows + 1, 2 * kPanelCols - 1, 33},
                                              {8 * kTileRows + 5, 3 * kPanelCols + 17, 1031},
                                              {3, 5, 2051}};
  for (auto [M, N, K] : shapes)
    for (bool ta : {false, true})
      for (bool tb : {false, true})
        for (float beta : {0.0f, 1.0f}) {
          const Tensor A = small_integers({M * K}, 1), B = small_integers({K * N}, 2);
          Tensor C = small_integers({M * N}, 3), R = C.clone();
          gemm_bf16(ta, tb, M, N, K, A.data(), B.data(), beta, C.data());
          gemm_bf16_ref(ta, tb, M, N, K, A.data(), B.data(), beta, R.data());
          INFO("M=" << M << " N=" << N << " K=" << K << " ta=" << ta << " tb=" << tb << " beta=" << beta);
          CHECK(dgtest::max_abs_diff(C, R) == 0);
        }
}

TEST_CASE("bf16 gemm: on normal inputs, within float32 summation error of the bf16-rounded product") {
  SKIP_WITHOUT_BF16();
  // |C − R| ≤ K·u·Σ_k |a_k·b_k| (γ_K: any summation order of exact products), R in double.
  const std::tuple<int, int, int> shapes[] = {{37, 70, 129}, {89, 256, 1141}, {13, 1141, 256}};
  for (auto [M, N, K] : shapes)
    for (bool ta : {false, true})
      for (bool tb : {false, true}) {
        const Tensor A = random_normal({M * K}, 4), B = random_normal({K * N}, 5);
        Tensor C = Tensor::full({M * N}, NAN), R = Tensor::empty({M * N});
        gemm_bf16(ta, tb, M, N, K, A.data(), B.data(), 0, C.data());
        gemm_bf16_ref(ta, tb, M, N, K, A.data(), B.data(), 0, R.data());
        const std::vector<double> scale = abs_products(ta, tb, M, N, K, A, B);
        int64_t outside = 0;
        for (int64_t i = 0; i < M * N; ++i)
          outside += !(std::abs(double(C[i]) - R[i]) <= K * kUnit * scale[i] + 1e-30);  // NaN counts
        INFO("M=" << M << " N=" << N << " K=" << K << " ta=" << ta << " tb=" << tb);
        CHECK(outside == 0);
      }
}

TEST_CASE("bf16 gemm: within bf16 rounding of the float32 product") {
  SKIP_WITHOUT_BF16();
  // Each input rounds by at most 2^-9 relative, a product by 2^-8 + 2^-18: per element
  // |C_bf16 − C_f32| ≤ (2^-8 + 2^-17 + 2K·u)·Σ|a·b|; and on random data the errors are random,
  // so the relative RMS error stays near 2^-9 (below 1e-2).
  const int M = 89, N = 1024, K = 256;
  const Tensor A = random_normal({M, K}, 6), B = random_normal({N, K}, 7);
  Tensor Cb = Tensor::empty({M, N}), Cf = Tensor::empty({M, N});
  gemm_bf16(false, true, M, N, K, A.data(), B.data(), 0, Cb.data());
  gemm(false, true, M, N, K, A.data(), B.data(), 0, Cf.data());
  const std::vector<double> scale = abs_products(false, true, M, N, K, A, B);
  double err2 = 0, ref2 = 0;
  int64_t outside = 0;
  for (int64_t i = 0; i < M * N; ++i) {
    const double d = double(Cb[i]) - Cf[i];
    outside += !(std::abs(d) <= (std::ldexp(1.0, -8) + std::ldexp(1.0, -17) + 2 * K * kUnit) * scale[i]);
    err2 += d * d;
    ref2 += double(Cf[i]) * Cf[i];
  }
  CHECK(outside == 0);
  const double rel_rms = std::sqrt(err2 / ref2);
  CHECK(rel_rms < 1e-2);
  CHECK(rel_rms > 1e-4);  // and it is bf16, not float32, arithmetic
}

TEST_CASE("bf16 packed gemm: a bf16 pack, with bias and strided rows, matches the reference") {
  SKIP_WITHOUT_BF16();
  const int M = 30, N = 70, K = 41, lda = 50, ldc = 90;
  const Tensor A = small_integers({M, lda}, 8), W = small_integers({N, K}, 9), b = small_integers({N}, 10);
  const PackedMatrix P(W.data(), N, K, Precision::BF16);
  REQUIRE(P.precision() == Precision::BF16);
  CHECK(P.bytes() == P.panels() * ((K + 1) / 2) * 2 * gemm_bf16_kernel::kPanelCols * 2);  // half of float32's
  Tensor C = Tensor::full({M, ldc}, 7);
  gemm_packed(M, A.data(), lda, P, b.data(), C.data(), ldc);
  Tensor Ac = Tensor::empty({M, K}), R = Tensor::empty({M, N});
  for (int i = 0; i < M; ++i)
    for (int k = 0; k < K; ++k) Ac[i * K + k] = A[i * lda + k];
  gemm_bf16_ref(false, true, M, N, K, Ac.data(), W.data(), 0, R.data());
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < N; ++j) REQUIRE(C[i * ldc + j] == R[i * N + j] + b[j]);
    for (int j = N; j < ldc; ++j) REQUIRE(C[i * ldc + j] == 7);  // the gap between rows is untouched
  }
  // A float32 request packs float32 panels, as before.
  CHECK(PackedMatrix(W.data(), N, K).precision() == Precision::Float32);
}

TEST_CASE("bf16 gemm: 1 and 2 threads, and any split of the rows, give the same bits") {
  SKIP_WITHOUT_BF16();
  const int saved = num_threads();
  // Threads split the panels (N wide), then the row tiles (N narrow).
  for (auto [M, N, K] : {std::tuple<int, int, int>{200, 300, 257}, std::tuple<int, int, int>{301, 40, 300}}) {
    const Tensor A = random_normal({M, K}, 11), B = random_normal({K, N}, 12);
    Tensor C1 = Tensor::empty({M, N}), C2 = Tensor::empty({M, N});
    set_num_threads(1);
    gemm_bf16(false, false, M, N, K, A.data(), B.data(), 0, C1.data());
    set_num_threads(2);
    gemm_bf16(false, false, M, N, K, A.data(), B.data(), 0, C2.data());
    INFO("M=" << M << " N=" << N << " K=" << K);
    CHECK(std::memcmp(C1.data(), C2.data(), sizeof(real) * M * N) == 0);
  }
  // The inference kernel gives each thread its own rows: rows [13, 57) alone equal those rows
  // of the whole product.
  const int M = 89, N = 768, K = 256;
  const Tensor X = random_normal({M, K}, 13), W = random_normal({N, K}, 14), b = random_normal({N}, 15);
  const PackedMatrix P(W.data(), N, K, Precision::BF16);
  Tensor whole = Tensor::empty({M, N}), part = Tensor::empty({44, N});
  gemm_packed(M, X.data(), K, P, b.data(), whole.data(), N);
  gemm_packed(44, X.data() + 13 * K, K, P, b.data(), part.data(), N);
  CHECK(std::memcmp(whole.data() + 13 * N, part.data(), sizeof(real) * 44 * N) == 0);
  set_num_threads(saved);
}

TEST_CASE("bf16 streamed gemm: both operands rounded in the loop equal gemm_bf16, 1 and 2 threads") {
  SKIP_WITHOUT_BF16();
  const int saved = num_threads();
  // op(A) = Aᵀ (the weight gradient gᵀ · X) and A; a depth past one block (1024), odd sizes.
  for (bool ta : {true, false})
    for (auto [M, N, K] : {std::tuple<int, int, int>{33, 70, 1500}, std::tuple<int, int, int>{200, 300, 257}}) {
      const Tensor A = ta ? random_normal({K, M}, 21) : random_normal({M, K}, 21), B = random_normal({K, N}, 22);
      Tensor want = Tensor::empty({M, N});
      gemm_bf16(ta, false, M, N, K, A.data(), B.data(), 0, want.data());
      for (int threads : {1, 2}) {
        set_num_threads(threads);
        Tensor got = Tensor::full({M, N}, 7);  // overwritten
        gemm_bf16_streamed(ta, M, N, K, A.data(), B.data(), got.data());
        INFO("ta=" << ta << " M=" << M << " N=" << N << " K=" << K << " threads " << threads);
        CHECK(std::memcmp(got.data(), want.data(), sizeof(real) * M * N) == 0);
        if (!ta) continue;
        // With Aᵀ's column sums (a bias gradient) from the same pass: the product unchanged and
        // the sums column_sums()'s bit for bit.
        Tensor with_sums = Tensor::full({M, N}, 7);
        std::vector<real> sums(M, 7), want_sums(M);
        gemm_bf16_streamed(ta, M, N, K, A.data(), B.data(), with_sums.data(), sums.data());
        column_sums(A.data(), K, M, want_sums.data());
        CHECK(std::memcmp(with_sums.data(), want.data(), sizeof(real) * M * N) == 0);
        CHECK(std::memcmp(sums.data(), want_sums.data(), sizeof(real) * M) == 0);
      }
    }
  set_num_threads(saved);
}

TEST_CASE("bf16 pair_rows: the pairs of A's rows, rounded, the odd depth's last half zero, with its column sums, 1 and 2 threads") {
  SKIP_WITHOUT_BF16();
  const int saved = num_threads();
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    const int64_t K = 75, M = 37;  // odd depth; M not a multiple of 16 (masked lanes)
    const Tensor A = random_normal({K, M}, 31);
    std::vector<uint16_t> out((K + 1) / 2 * M * 2, 0xffff);
    std::vector<uint16_t> out_summing(out);  // the columns' split, with their sums
    std::vector<real> sums(M, 7);
    gemm_bf16_kernel::pair_rows(A.data(), K, M, out.data());
    gemm_bf16_kernel::pair_rows(A.data(), K, M, out_summing.data(), sums.data());
    for (int64_t kp = 0; kp < (K + 1) / 2; ++kp)
      for (int64_t i = 0; i < M; ++i)
        for (int h = 0; h < 2; ++h) {
          const int64_t k = 2 * kp + h;
          const uint16_t want = k < K ? bf16_bits(A[k * M + i]) : 0;
          REQUIRE(out[2 * (kp * M + i) + h] == want);
          REQUIRE(out_summing[2 * (kp * M + i) + h] == want);
        }
    for (int64_t i = 0; i < M; ++i) {
      double acc = 0;  // in row order, in double
      for (int64_t k = 0; k < K; ++k) acc += A[k * M + i];
      REQUIRE(sums[i] == static_cast<real>(acc));
    }
  }
  set_num_threads(saved);
}

TEST_CASE("bf16: precision names parse, and unknown ones are errors naming the option") {
  CHECK(parse_precision("float32", "--precision") == Precision::Float32);
  CHECK(parse_precision("bf16", "--precision") == Precision::BF16);
  CHECK(std::string(precision_name(Precision::BF16)) == "bf16");
  CHECK_THROWS_WITH(parse_precision("fp16", "--precision"), Catch::Contains("--precision") && Catch::Contains("fp16"));
  CHECK(effective_precision(Precision::Float32) == Precision::Float32);
  CHECK(effective_precision(Precision::BF16) == (bf16_supported() ? Precision::BF16 : Precision::Float32));
  CHECK(precision_fallback_note(Precision::BF16).empty() == bf16_supported());
}

namespace {
// x (rows, cols) -> its bf16 bits in rows of ld values, the pad zero.
std::vector<uint16_t> bf16_rows(const Tensor& x, int64_t rows, int64_t cols, int64_t ld) {
  std::vector<uint16_t> out(rows * ld, 0);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c) out[r * ld + c] = bf16_bits(x[r * cols + c]);
  return out;
}
}  // namespace

TEST_CASE("bf16 gemm on operands held as bf16 bits: the products of their float32 values, bit for bit, 1 and 2 threads") {
  SKIP_WITHOUT_BF16();
  const int saved = num_threads();
  // An odd depth (a padded pair) and a depth past one block (1024); partial panels and tiles.
  for (auto [M, N, K] : {std::tuple<int64_t, int64_t, int64_t>{61, 45, 37}, std::tuple<int64_t, int64_t, int64_t>{30, 70, 1500}}) {
    const int64_t ld = K + K % 2;
    const Tensor A = random_normal({M, K}, 41), W = random_normal({N, K}, 42), bias = random_normal({N}, 43);
    const std::vector<uint16_t> a_bits = bf16_rows(A, M, K, ld);
    Tensor want = Tensor::empty({M, N});  // A · Wᵀ + bias from the float32 A
    gemm_packed(M, A.data(), K, PackedMatrix(W.data(), N, K, Precision::BF16), bias.data(), want.data(), N);
    // The weight gradient's form: Gᵀ · B, B (K2, N2) held as bits, G (K2, M2) float32.
    const int64_t K2 = M, M2 = N, N2 = K;  // depth = A's rows
    const Tensor G = random_normal({K2, M2}, 44);
    Tensor want_dw = Tensor::empty({M2, N2});
    std::vector<real> want_sums(M2);
    gemm_bf16_streamed(true, M2, N2, K2, G.data(), A.data(), want_dw.data());
    column_sums(G.data(), K2, M2, want_sums.data());
    for (int threads : {1, 2}) {
      set_num_threads(threads);
      INFO("M=" << M << " N=" << N << " K=" << K << " threads " << threads);
      const PackedMatrix P(W.data(), N, K, Precision::BF16);
      Tensor got = Tensor::full({M, N}, 7);
      gemm_bf16_kernel::run_blocked_rows_of_pairs(M, N, K, a_bits.data(), ld / 2, P.bf16_panels(), bias.data(),
                                                  got.data(), N);
      CHECK(std::memcmp(got.data(), want.data(), sizeof(real) * M * N) == 0);
      Tensor got_dw = Tensor::full({M2, N2}, 7);
      std::vector<real> sums(M2, 7);
      gemm_bf16_streamed_bits(M2, N2, K2, G.data(), a_bits.data(), ld, got_dw.data(), sums.data());
      CHECK(std::memcmp(got_dw.data(), want_dw.data(), sizeof(real) * M2 * N2) == 0);
      CHECK(std::memcmp(sums.data(), want_sums.data(), sizeof(real) * M2) == 0);
    }
  }
  set_num_threads(saved);
}

TEST_CASE("bf16 GELU on bf16 storage: gelu_forward/gelu_backward's values on the rounded input, dropout and all") {
  SKIP_WITHOUT_BF16();
  const int saved = num_threads();
  const int64_t rows = 301, cols = 37, ld = 38;  // odd width: a pad value per row; blocks of several rows
  const Tensor h = random_normal({rows, cols}, 51, 2.0), dy = random_normal({rows, cols}, 52);
  for (bool dropout : {false, true}) {
    Generator gen(53);
    const DropoutMask mask = DropoutMask::draw(gen, dropout ? 0.3 : 0.0, true, rows * cols);
    // The composed float32 path: h rounded, GELU (with the mask), the result rounded.
    Tensor hr = h.clone(), act = Tensor::empty({rows, cols}), dx_want = Tensor::empty({rows, cols});
    for (int64_t i = 0; i < hr.numel(); ++i) hr[i] = round_to_bf16(hr[i]);
    gelu_forward(hr.data(), act.data(), rows * cols, mask);
    gelu_backward(hr.data(), dy.data(), dx_want.data(), rows * cols, mask);
    const std::vector<uint16_t> act_want = bf16_rows(act, rows, cols, ld);
    for (int threads : {1, 2}) {
      set_num_threads(threads);
      INFO("dropout " << dropout << ", threads " << threads);
      std::vector<uint16_t> h_bits(rows * cols, 0xffff), act_bits(rows * ld, 0xffff), again(rows * ld, 0xffff);
      round_gelu_bf16(h.data(), h_bits.data(), act_bits.data(), rows, cols, ld, mask);
      for (int64_t i = 0; i < rows * cols; ++i) REQUIRE(h_bits[i] == bf16_bits(h[i]));
      CHECK(act_bits == act_want);  // the pads zero too
      gelu_bf16(h_bits.data(), again.data(), rows, cols, ld, mask);
      CHECK(again == act_want);
      Tensor dx = Tensor::full({rows, cols}, 7);
      gelu_backward_bf16(h_bits.data(), dy.data(), dx.data(), rows * cols, mask);
      CHECK(std::memcmp(dx.data(), dx_want.data(), sizeof(real) * rows * cols) == 0);
    }
  }
  set_num_threads(saved);
}

TEST_CASE("bf16 pack_panels of rows contiguous in k: each pair in its panel place, padding zero, 1 and 2 threads") {
  SKIP_WITHOUT_BF16();
  const int saved = num_threads();
  constexpr int64_t P = gemm_bf16_kernel::kPanelCols;
  // A partial panel and 8-row group, odd depths, a row stride past K (attention's keys).
  for (auto [N, K, sn] : {std::tuple<int64_t, int64_t, int64_t>{88, 33, 40}, std::tuple<int64_t, int64_t, int64_t>{5, 2, 2},
                          std::tuple<int64_t, int64_t, int64_t>{64, 1025, 1025}, std::tuple<int64_t, int64_t, int64_t>{33, 17, 17}}) {
    const Tensor W = random_normal({N * sn}, 71);
    const int64_t pairs = (K + 1) / 2, panels = (N + P - 1) / P;
    for (int threads : {1, 2}) {
      set_num_threads(threads);
      INFO("N=" << N << " K=" << K << " sn=" << sn << " threads " << threads);
      PanelBuffer buffer(panels * pairs * 2 * P * int64_t(sizeof(uint16_t)));
      uint16_t* out = buffer.as<uint16_t>();
      std::fill(out, out + panels * pairs * 2 * P, uint16_t(0xffff));
      gemm_bf16_kernel::pack_panels(W.data(), N, K, sn, 1, out);
      for (int64_t j = 0; j < panels * P; ++j)
        for (int64_t k = 0; k < 2 * pairs; ++k) {
          const uint16_t want = j < N && k < K ? bf16_bits(W[j * sn + k]) : 0;
          REQUIRE(out[(j / P) * pairs * 2 * P + (k / 2) * 2 * P + 2 * (j % P) + k % 2] == want);
        }
    }
  }
  set_num_threads(saved);
}
