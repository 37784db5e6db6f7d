// gemm_packed_accumulate: a Linear over concatenated inputs computed one column block at a time
// must give the bits of the whole product (gemm_packed), in float32 and in bf16.
#include <catch2/catch.hpp>

#include <vector>

#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include "tensor/packed_accumulate.hpp"

using namespace dg;

namespace {
// W (N, K) with columns split at `cuts`; A (M, K). Whole product vs block by block, the first
// block with the bias.
void check_blocks(int64_t M, int64_t N, const std::vector<int64_t>& cuts, Precision precision) {
  const int64_t K = cuts.back();
  const Tensor W = dgtest::random_uniform(Shape{N, K}, 1), A = dgtest::random_uniform(Shape{M, K}, 2);
  const Tensor bias = dgtest::random_uniform(Shape{N}, 3);
  Tensor whole = Tensor::empty(Shape{M, N}), blocks = Tensor::empty(Shape{M, N});  // (M, N)
  gemm_packed(M, A.data(), K, PackedMatrix(W.data(), N, K, precision), bias.data(), whole.data(), N);
  int64_t k0 = 0;
  for (size_t b = 0; b < cuts.size(); ++b) {
    const int64_t width = cuts[b] - k0;
    const PackedMatrix block(W.data() + k0, N, width, K, 1, precision);  // columns [k0, cuts[b])
    if (b == 0) gemm_packed(M, A.data(), K, block, bias.data(), blocks.data(), N);
    else gemm_packed_accumulate(M, A.data() + k0, K, block, blocks.data(), N);
    k0 = cuts[b];
  }
  INFO("M " << M << " N " << N << " K " << K << (precision == Precision::BF16 ? " bf16" : " float32"));
  CHECK(dgtest::max_abs_diff(blocks, whole) == 0);
}
}  // namespace

TEST_CASE("gemm_packed_accumulate: block by block equals the whole product bit for bit") {
  for (Precision p : {Precision::Float32, Precision::BF16}) {
    check_blocks(13, 40, {16, 32, 37}, p);         // odd last block, a partial panel, a partial tile
    check_blocks(89, 256, {256, 512, 576}, p);     // input_process2 of the DSG model
    check_blocks(1, 70, {8, 2048, 2100}, p);       // one row, a long middle block
  }
  check_blocks(7, 33, {5, 12, 19}, Precision::Float32);  // float32: any widths
}
