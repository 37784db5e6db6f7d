// Tensor basics: shapes, views that share storage, explicit copies, errors that name shapes.
#include <catch2/catch.hpp>

#include "tensor/tensor.hpp"

using namespace dg;

TEST_CASE("tensor: storage is 64-byte aligned and shared by views") {
  Tensor t = Tensor::from({2, 3}, {0, 1, 2, 3, 4, 5}, "t");
  CHECK(reinterpret_cast<uintptr_t>(t.data()) % 64 == 0);
  Tensor v = t.reshape({3, -1});
  CHECK(v.shape() == Shape{3, 2});
  CHECK(v.shares_storage_with(t));
  v[5] = 50;
  CHECK(t[5] == 50);
  Tensor r = t.rows(1, 1);
  CHECK(r.shape() == Shape{1, 3});
  CHECK(r[0] == 3);
  CHECK(r.shares_storage_with(t));
  Tensor c = t.clone();
  c[0] = -1;
  CHECK(t[0] == 0);
  CHECK_FALSE(c.shares_storage_with(t));
}

TEST_CASE("tensor: permute and transpose copy into the new layout") {
  // t[i][j][k] = 100i + 10j + k, shape (2, 3, 4)
  Tensor t = Tensor::empty({2, 3, 4}, "t");
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) t[(i * 3 + j) * 4 + k] = 100 * i + 10 * j + k;
  Tensor p = t.permute({2, 0, 1});  // (4, 2, 3): p[k][i][j] = t[i][j][k]
  REQUIRE(p.shape() == Shape{4, 2, 3});
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) CHECK(p[(k * 2 + i) * 3 + j] == 100 * i + 10 * j + k);
  Tensor tt = t.transpose(0, 1);  // (3, 2, 4)
  CHECK(tt[(2 * 2 + 1) * 4 + 3] == 100 + 20 + 3);
  Tensor n = t.narrow(1, 1, 2);  // (2, 2, 4)
  CHECK(n.shape() == Shape{2, 2, 4});
  CHECK(n[(1 * 2 + 1) * 4 + 2] == 100 + 20 + 2);
}

TEST_CASE("tensor: shape errors name the tensor and both shapes") {
  Tensor t = Tensor::zeros({2, 3}, "weights");
  CHECK_THROWS_WITH(t.reshape({4, 2}), Catch::Contains("weights(2, 3)") && Catch::Contains("(4, 2)"));
  CHECK_THROWS_WITH(t.reshape({-1, -1}), Catch::Contains("only one axis"));
  CHECK_THROWS_WITH(t.rows(1, 5), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(t.narrow(1, 2, 2), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(t.permute({0, 0}), Catch::Contains("repeated"));
  CHECK_THROWS_WITH(t.dim(2), Catch::Contains("axis 2 out of range"));
  CHECK_THROWS_WITH(broadcast_shapes({2, 3}, {4, 3}), Catch::Contains("(2, 3)") && Catch::Contains("(4, 3)"));
  CHECK_THROWS_WITH(Tensor::from({2, 2}, {1, 2, 3}, "m"), Catch::Contains("needs 4 values"));
  CHECK(broadcast_shapes({2, 1, 4}, {3, 1}) == Shape{2, 3, 4});
}

TEST_CASE("tensor: live bytes are counted") {
  const int64_t before = Storage::live_bytes();
  {
    Tensor t = Tensor::zeros({1000}, "t");
    CHECK(Storage::live_bytes() - before == static_cast<int64_t>(1000 * sizeof(real)));
    Tensor view = t.reshape({10, 100});
    CHECK(Storage::live_bytes() - before == static_cast<int64_t>(1000 * sizeof(real)));
  }
  CHECK(Storage::live_bytes() == before);
}
