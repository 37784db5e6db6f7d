#include <catch2/catch.hpp>

#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include <cmath>
#include <tuple>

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
