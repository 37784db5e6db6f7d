// Graph mechanics: accumulation, release after backward, no_grad, deep graphs, errors.
#include <catch2/catch.hpp>

#include "autograd/ops.hpp"
#include "gradcheck.hpp"

using namespace dg;
using dgtest::random_tensor;

TEST_CASE("graph: leaf gradients accumulate across backward calls until zero_grad") {
  Var w = Var::parameter(Tensor::from({3}, {1, 2, 3}, "w"));
  sum(w * w).backward();
  CHECK(w.grad()[2] == Approx(6));
  sum(w * w).backward();
  CHECK(w.grad()[2] == Approx(12));
  w.zero_grad();
  CHECK_FALSE(w.grad().defined());
  sum(w * 3.0).backward();
  CHECK(w.grad()[0] == Approx(3));
}

TEST_CASE("graph: backward releases the graph and intermediate gradients") {
  const int64_t nodes_before = Node::live_count();
  Var w = Var::parameter(random_tensor({16, 16}, 1));
  Var h;
  {
    Var loss = sum(gelu(matmul(Var(random_tensor({4, 16}, 2)), w)));
    h = loss;
    CHECK(Node::live_count() > nodes_before);
    loss.backward();
  }
  CHECK(Node::live_count() == nodes_before);  // released by backward although `h` is alive
  CHECK(w.grad().defined());
  CHECK_FALSE(h.grad().defined());            // a non-leaf keeps no gradient
}

TEST_CASE("graph: a no_grad forward records nothing and retains no activations") {
  Var w = Var::parameter(random_tensor({64, 64}, 3));
  const Tensor x = random_tensor({32, 64}, 4);
  const int64_t nodes_before = Node::live_count();
  const int64_t bytes_before = Storage::live_bytes();
  Var y;
  {
    NoGradGuard guard;
    CHECK_FALSE(grad_enabled());
    y = layer_norm(gelu(linear(Var(x), w, Var())), Var(Tensor::full({64}, 1)), Var(Tensor::zeros({64})));
    y = softmax(matmul(y, y, false, true));
  }
  CHECK(grad_enabled());
  CHECK(Node::live_count() == nodes_before);
  CHECK_FALSE(y.requires_grad());
  // Only the output itself is alive: 32×32 values.
  CHECK(Storage::live_bytes() - bytes_before == static_cast<int64_t>(32 * 32 * sizeof(real)));
  // With recording on, the same forward keeps its activations.
  Var z = softmax(matmul(linear(Var(x), w, Var()), w));
  CHECK(Node::live_count() > nodes_before);
  CHECK(Storage::live_bytes() - bytes_before > static_cast<int64_t>(3 * 32 * 64 * sizeof(real)));
}

TEST_CASE("graph: a very deep chain backpropagates without recursion") {
  Var x = Var::parameter(Tensor::from({1}, {0.5}, "x"));
  Var y = x;
  for (int i = 0; i < 200000; ++i) y = y * 1.0 + 0.0;
  sum(y).backward();
  CHECK(x.grad()[0] == Approx(1.0));
}

TEST_CASE("graph: only inputs that require grad receive gradients") {
  Var a = Var::parameter(random_tensor({3}, 5));
  Var b(random_tensor({3}, 6));  // a constant
  sum(a * b).backward();
  CHECK(a.grad().defined());
  CHECK_FALSE(b.grad().defined());
  CHECK(a.grad()[1] == Approx(b.value()[1]));
}

TEST_CASE("graph: detach cuts the graph") {
  Var a = Var::parameter(Tensor::from({2}, {1, 2}, "a"));
  Var d = (a * 2.0).detach();
  CHECK_FALSE(d.requires_grad());
  sum(a * d).backward();
  CHECK(a.grad()[1] == Approx(4.0));  // d treated as the constant 2a
}

TEST_CASE("graph: errors name the shapes") {
  Var a(Tensor::zeros({2, 3}, "a")), b(Tensor::zeros({4, 5}, "b"));
  CHECK_THROWS_WITH(add(a, b), Catch::Contains("(2, 3)") && Catch::Contains("(4, 5)"));
  CHECK_THROWS_WITH(matmul(a, b), Catch::Contains("a(2, 3)") && Catch::Contains("b(4, 5)"));
  CHECK_THROWS_WITH(linear(a, b, Var()), Catch::Contains("does not fit"));
  Var p = Var::parameter(Tensor::zeros({2, 3}, "p"));
  CHECK_THROWS_WITH((p * 2.0).backward(), Catch::Contains("one-element"));
  CHECK_THROWS_WITH(a.backward(Tensor::zeros({2, 3})), Catch::Contains("does not require grad"));
  CHECK_THROWS_WITH(concat({a, b}, 0), Catch::Contains("does not fit"));
  CHECK_THROWS_WITH(reshape(a, {4, 2}), Catch::Contains("cannot reshape"));
}
