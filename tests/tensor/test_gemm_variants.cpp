// The float32 micro-kernel's variants (tensor/gemm_tile.hpp, tensor/cpu_isa.hpp): each one this
// CPU runs computes the same products as the naive reference, and the AVX-512 and AVX2 variants
// (both FMA) give the same bits.
#include <catch2/catch.hpp>

#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include <cmath>
#include <tuple>
#include <vector>

#include "tensor/cpu_isa.hpp"
#include "tensor/gemm.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/tensor.hpp"
#include "tensor/threads.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_normal;

namespace {
// Below, at and past the tiles of 6 and 12 rows and the 32-column panel; the model's shapes.
const std::tuple<int, int, int> kShapes[] = {{1, 1, 1},    {5, 31, 7},    {6, 32, 9},     {7, 33, 300},
                                             {12, 64, 17}, {13, 65, 260}, {89, 256, 64},  {64, 48, 1030},
                                             {131, 20, 600}};
}  // namespace

TEST_CASE("gemm variants: every available variant matches the naive product, every transpose and beta") {
  for (Isa isa : available_isas())
    for (auto [M, N, K] : kShapes)
      for (int ta = 0; ta < 2; ++ta)
        for (int tb = 0; tb < 2; ++tb)
          for (float beta : {0.0f, 1.0f}) {
            const Tensor A = random_normal({M * K}, 1), B = random_normal({K * N}, 2), C0 = random_normal({M * N}, 3);
            Tensor C = C0.clone(), R = C0.clone();
            gemm(ta, tb, M, N, K, A.data(), B.data(), beta, C.data(), isa);
            gemm_ref(ta, tb, M, N, K, A.data(), B.data(), beta, R.data());
            INFO(isa_name(isa) << " M=" << M << " N=" << N << " K=" << K << " ta=" << ta << " tb=" << tb << " beta=" << beta);
            CHECK(max_abs_diff(C, R) < 2e-5 * std::sqrt(K));
          }
}

TEST_CASE("gemm variants: packed products with a bias match the reference, and AVX-512 and AVX2 agree bit for bit") {
  const std::vector<Isa> isas = available_isas();
  for (auto [M, N, K] : kShapes)
    for (bool bias : {false, true}) {
      const Tensor A = random_normal({M, K}, 4), W = random_normal({N, K}, 5), b = random_normal({N}, 6);
      const PackedMatrix P(W.data(), N, K);
      Tensor R = Tensor::empty({M, N});
      gemm_packed_ref(M, A.data(), K, W.data(), N, K, bias ? b.data() : nullptr, R.data(), N);
      std::vector<Tensor> out;
      for (Isa isa : isas) {
        Tensor C = Tensor::full({M, N}, NAN);
        gemm_packed(M, A.data(), K, P, bias ? b.data() : nullptr, C.data(), N, isa);
        INFO(isa_name(isa) << " M=" << M << " N=" << N << " K=" << K << " bias=" << bias);
        CHECK(max_abs_diff(C, R) < 2e-5 * std::sqrt(K));  // every element written (NaN fails)
        out.push_back(C);
      }
      if (isa_available(Isa::AVX512)) {  // then AVX2 is available too: isas = generic, avx2, avx512
        INFO("M=" << M << " N=" << N << " K=" << K << " bias=" << bias);
        CHECK(max_abs_diff(out[1], out[2]) == 0);
      }
    }
}

TEST_CASE("gemm variants: each variant gives the same bits at 1 and 2 threads") {
  const int M = 178, N = 256, K = 300;  // enough work to split over the team
  const Tensor A = random_normal({M * K}, 7), B = random_normal({K * N}, 8);
  const int saved = num_threads();
  for (Isa isa : available_isas())
    for (int tb = 0; tb < 2; ++tb) {
      Tensor one = Tensor::empty({M, N}), two = Tensor::empty({M, N});
      set_num_threads(1);
      gemm(false, tb, M, N, K, A.data(), B.data(), 0, one.data(), isa);
      set_num_threads(2);
      gemm(false, tb, M, N, K, A.data(), B.data(), 0, two.data(), isa);
      INFO(isa_name(isa) << " tb=" << tb);
      CHECK(max_abs_diff(one, two) == 0);
    }
  set_num_threads(saved);
}
