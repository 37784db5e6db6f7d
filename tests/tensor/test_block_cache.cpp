#include <catch2/catch.hpp>

#include "tensor/block_cache.hpp"
#include "tensor/storage.hpp"
#include "tensor/tensor.hpp"

using namespace dg;

TEST_CASE("block cache: a freed large buffer serves the next request of its size, within its bound") {
  block_cache::trim();
  const int64_t mapped0 = block_cache::mapped_bytes();
  const size_t big = 3 * block_cache::kMinBytes + 100;
  void* a = block_cache::allocate(big);
  REQUIRE(reinterpret_cast<uintptr_t>(a) % 4096 == 0);
  static_cast<char*>(a)[big - 1] = 1;  // the whole request is usable
  block_cache::release(a, big);
  CHECK(block_cache::cached_bytes() >= static_cast<int64_t>(big));
  void* b = block_cache::allocate(big - 50);  // same 64 KiB granule: the same block again
  CHECK(b == a);
  CHECK(block_cache::cached_bytes() == 0);
  // A size never seen maps a new block; trim() unmaps what is cached.
  void* c = block_cache::allocate(5 * block_cache::kMinBytes);
  CHECK(c != b);
  block_cache::release(b, big - 50);
  block_cache::release(c, 5 * block_cache::kMinBytes);
  CHECK(block_cache::mapped_bytes() - mapped0 == block_cache::cached_bytes());
  block_cache::trim();
  CHECK(block_cache::cached_bytes() == 0);
  CHECK(block_cache::mapped_bytes() == mapped0);
}

TEST_CASE("block cache: large tensors go through it and keep their values and alignment") {
  block_cache::trim();
  const int64_t n = 2 * static_cast<int64_t>(block_cache::kMinBytes / sizeof(real));
  {
    Tensor t = Tensor::full(Shape{n}, 2.5f);
    CHECK(reinterpret_cast<uintptr_t>(t.data()) % 64 == 0);
    CHECK(t[n - 1] == 2.5f);
    CHECK(block_cache::mapped_bytes() >= n * static_cast<int64_t>(sizeof(real)));
  }
  CHECK(block_cache::cached_bytes() >= n * static_cast<int64_t>(sizeof(real)));  // kept for the next step
  Tensor again = Tensor::zeros(Shape{n});
  CHECK(block_cache::cached_bytes() == 0);
  CHECK(again[0] == 0);
  CHECK(again[n - 1] == 0);
}
