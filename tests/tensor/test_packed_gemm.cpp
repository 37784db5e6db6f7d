#include <catch2/catch.hpp>

#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include <cmath>
#include <tuple>

#include "tensor/activations.hpp"
#include "tensor/cpu_isa.hpp"
#include "tensor/gemm.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_normal;

TEST_CASE("packed gemm: matches the naive product on edge tiles, partial panels and the model's shapes") {
  using packed_gemm::kPanelCols;
  constexpr int kTileRows = packed_gemm::kMaxTileRows;
  // M below, at and past a tile; N below, at and past a panel; K down to 1; the last: more rows
  // than one row block of run_blocked (4 MiB of A: 85 tiles at K = 1024), so a panel meets two.
  const std::tuple<int, int, int> shapes[] = {
      {1, 1, 1},        {1, 192, 9128}, {kTileRows - 1, kPanelCols + 3, 7}, {kTileRows, kPanelCols, 5},
      {kTileRows + 1, 2 * kPanelCols - 1, 33}, {89, 768, 256},        {89, 1141, 256},
      {88, 256, 1141},  {178, 64, 1024}, {7, 5, 300}, {1100, 40, 1024}};
  for (auto [M, N, K] : shapes)
    for (bool bias : {false, true}) {
      const Tensor A = random_normal({M, K}, 1), W = random_normal({N, K}, 2), b = random_normal({N}, 3);
      Tensor C = Tensor::full({M, N}, NAN), R = Tensor::empty({M, N});
      const PackedMatrix P(W.data(), N, K);
      REQUIRE(P.panels() == (N + kPanelCols - 1) / kPanelCols);
      gemm_packed(M, A.data(), K, P, bias ? b.data() : nullptr, C.data(), N);
      gemm_packed_ref(M, A.data(), K, W.data(), N, K, bias ? b.data() : nullptr, R.data(), N);
      INFO("M=" << M << " N=" << N << " K=" << K << " bias=" << bias);
      CHECK(max_abs_diff(C, R) < 2e-5 * std::sqrt(K));  // every element written (NaN fails)
    }
}

TEST_CASE("packed gemm: strided rows of A and C, and agreement with the general gemm") {
  const int M = 30, N = 70, K = 40, lda = 50, ldc = 90;
  const Tensor A = random_normal({M, lda}, 4), W = random_normal({N, K}, 5);
  Tensor C = Tensor::full({M, ldc}, 7), R = Tensor::full({M, ldc}, 7), G = Tensor::empty({M, N});
  const PackedMatrix P(W.data(), N, K);
  gemm_packed(M, A.data(), lda, P, nullptr, C.data(), ldc);
  gemm_packed_ref(M, A.data(), lda, W.data(), N, K, nullptr, R.data(), ldc);
  CHECK(max_abs_diff(C, R) < 1e-4);
  for (int i = 0; i < M; ++i)
    for (int j = N; j < ldc; ++j) REQUIRE(C[i * ldc + j] == 7);  // the gap between rows is untouched
  // The general GEMM on a compact copy of A gives the same product.
  Tensor Ac = Tensor::empty({M, K});
  for (int i = 0; i < M; ++i)
    for (int k = 0; k < K; ++k) Ac[i * K + k] = A[i * lda + k];
  gemm(false, true, M, N, K, Ac.data(), W.data(), 0, G.data());
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < N; ++j) REQUIRE(std::abs(G[i * N + j] - C[i * ldc + j]) < 1e-4);
}

TEST_CASE("packed gemm: an empty weight is an error") {
  const Tensor W = Tensor::zeros({0, 4});
  CHECK_THROWS_WITH(PackedMatrix(W.data(), 0, 4), Catch::Contains("nothing to pack"));
}

TEST_CASE("packed gemm: the GELU epilogue gives the bits of the product followed by gelu_forward") {
  // Tiles below, at and past the tile and panel sizes; rows of C wider than N (the gap stays
  // untouched); WavLM's fc1 at a short window (N = 4096, rows padded by 16).
  const std::tuple<int, int, int, int> shapes[] = {{1, 1, 1, 1},      {5, 31, 7, 40},    {12, 32, 9, 32},
                                                   {13, 65, 260, 80}, {50, 300, 64, 316}, {30, 4096, 1024, 4112}};
  for (auto [M, N, K, ldc] : shapes)
    for (Isa isa : available_isas()) {
      const Tensor A = random_normal({M, K}, 11), W = random_normal({N, K}, 12), b = random_normal({N}, 13);
      const PackedMatrix P(W.data(), N, K);
      Tensor fused = Tensor::full({M, ldc}, 7), two_pass = Tensor::full({M, ldc}, 7);
      gemm_packed(M, A.data(), K, P, b.data(), fused.data(), ldc, PackedEpilogue::Gelu, isa);
      gemm_packed(M, A.data(), K, P, b.data(), two_pass.data(), ldc, isa);
      for (int i = 0; i < M; ++i) gelu_forward(two_pass.data() + i * ldc, two_pass.data() + i * ldc, N);
      INFO(isa_name(isa) << " M=" << M << " N=" << N << " K=" << K << " ldc=" << ldc);
      CHECK(max_abs_diff(fused, two_pass) == 0);  // the gaps too: both still 7
      // And against the double reference: GELU of the naive product.
      Tensor ref = Tensor::empty({M, N});
      gemm_packed_ref(M, A.data(), K, W.data(), N, K, b.data(), ref.data(), N);
      gelu_forward_ref(ref.data(), ref.data(), M * N);
      double diff = 0;
      for (int i = 0; i < M; ++i)
        for (int j = 0; j < N; ++j) diff = std::max(diff, double(std::abs(fused[i * ldc + j] - ref[i * N + j])));
      CHECK(diff < 2e-5 * std::sqrt(K));
    }
  // A bf16 pack (no epilogue in its loop: a pass over C after it) gives the same bits too.
  if (bf16_supported()) {
    const int M = 30, N = 300, K = 64, ldc = 316;
    const Tensor A = random_normal({M, K}, 14), W = random_normal({N, K}, 15), b = random_normal({N}, 16);
    const PackedMatrix P(W.data(), N, K, Precision::BF16);
    Tensor fused = Tensor::full({M, ldc}, 7), two_pass = Tensor::full({M, ldc}, 7);
    gemm_packed(M, A.data(), K, P, b.data(), fused.data(), ldc, PackedEpilogue::Gelu);
    gemm_packed(M, A.data(), K, P, b.data(), two_pass.data(), ldc);
    for (int i = 0; i < M; ++i) gelu_forward(two_pass.data() + i * ldc, two_pass.data() + i * ldc, N);
    CHECK(max_abs_diff(fused, two_pass) == 0);
  }
}
