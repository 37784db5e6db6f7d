// Graph mechanics: accumulation, release after backward, no_grad, deep graphs, the graph
// dump, and errors that name their op. Each op's own gradients: test_op_gradients.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "autograd/ops.hpp"
#include "common/gradcheck.hpp"
#include "common/tensor_compare.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_uniform;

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
  Var w = Var::parameter(random_uniform({16, 16}, 1));
  Var h;
  {
    Var loss = sum(gelu(matmul(Var(random_uniform({4, 16}, 2)), w)));
    h = loss;
    CHECK(Node::live_count() > nodes_before);
    loss.backward();
  }
  CHECK(Node::live_count() == nodes_before);  // released by backward although `h` is alive
  CHECK(w.grad().defined());
  CHECK_FALSE(h.grad().defined());            // a non-leaf keeps no gradient
}

TEST_CASE("graph: a no_grad forward records nothing and retains no activations") {
  Var w = Var::parameter(random_uniform({64, 64}, 3));
  const Tensor x = random_uniform({32, 64}, 4);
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
  Var a = Var::parameter(random_uniform({3}, 5));
  Var b(random_uniform({3}, 6));  // a constant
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

TEST_CASE("graph: a value used by several consumers gets every contribution") {
  const Tensor a = random_uniform({4, 3}, 7);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[0] * v[0] + v[0]; }, (std::vector<Tensor>{a}), 1e-6);
  CHECK_GRADIENTS(
      [](const std::vector<Var>& v) {
        Var h = gelu(v[0]);
        return matmul(h, h, false, true) + sum(h, 1, true);  // h reused by three consumers
      },
      (std::vector<Tensor>{a}), 1e-6);
}

TEST_CASE("graph: a small network end to end against central differences") {
  const Tensor x = random_uniform({2, 5, 6}, 120), w1 = random_uniform({8, 6}, 121), b1 = random_uniform({8}, 122);
  const Tensor lw = random_uniform({8}, 123, 0.5, 1.5), lb = random_uniform({8}, 124);
  const Tensor target = random_uniform({2, 5, 8}, 125);
  CHECK_GRADIENTS(
      [&](const std::vector<Var>& v) {
        Var h = layer_norm(gelu(linear(v[0], v[1], v[2])), v[3], v[4]);
        Var scores = softmax(matmul(h, h, false, true) * 0.3);
        return mse_loss(matmul(scores, h) + h, target);
      },
      (std::vector<Tensor>{x, w1, b1, lw, lb}), 1e-6);
}

TEST_CASE("graph: print_graph lists each node once with its op, output and inputs") {
  Var w = Var::parameter(Tensor::full({3, 2}, 0.5, "w"));
  Var x(Tensor::full({4, 2}, 1, "x"));
  Var h = gelu(linear(x, w, Var()));
  Var loss = sum(h * h);  // h used twice: one node
  std::ostringstream os;
  print_graph(loss, os);
  const std::string g = os.str();
  INFO(g);
  CHECK_THAT(g, Catch::StartsWith("sum "));  // the root first, in backward() order
  CHECK_THAT(g, Catch::Contains("mul ") && Catch::Contains("gelu(4, 3) <- w.out(4, 3)"));
  CHECK_THAT(g, Catch::Contains("linear") && Catch::Contains("x(4, 2) (constant) w(3, 2) (leaf)"));
  CHECK_THAT(g, Catch::EndsWith("4 nodes\n"));
  std::vector<std::string> ops;
  for_each_node(loss, [&](const VarImpl&, const Node& n) { ops.push_back(n.op); });
  CHECK(ops == std::vector<std::string>{"sum", "mul", "gelu", "linear"});
}

TEST_CASE("graph: backward errors name the op whose backward failed") {
  Var x = Var::parameter(Tensor::zeros({3}, "x"));
  // A gradient of the wrong shape, handed to add().
  Var bad = record(x.value().clone(), "wrong_shape_op", {&x},
                   [](const BackwardContext& c) { c.add(0, Tensor::zeros({7})); });
  CHECK_THROWS_WITH(sum(bad).backward(), Catch::Contains("backward of wrong_shape_op") &&
                                             Catch::Contains("(7,)") && Catch::Contains("x(3,)"));
  // Any other error thrown inside a backward function.
  Var failing = record(x.value().clone(), "failing_op", {&x},
                       [](const BackwardContext&) { DG_FAIL("kernel refused"); });
  CHECK_THROWS_WITH(sum(failing).backward(),
                    Catch::Contains("backward of failing_op (output ") && Catch::Contains("kernel refused"));
}

TEST_CASE("graph: with gradient checks on, a non-finite gradient names its op") {
  Var a = Var::parameter(Tensor::full({2}, 1, "a"));
  Var b(Tensor::from({2}, {2, 0}, "b"));
  REQUIRE_FALSE(gradient_checks());
  sum(a / b).backward();  // off: the infinity passes silently
  CHECK(std::isinf(a.grad()[1]));
  set_gradient_checks(true);
  a.zero_grad();
  CHECK_THROWS_WITH(sum(a / b).backward(), Catch::Contains("backward of div: non-finite gradient") &&
                                               Catch::Contains("element 1") && Catch::Contains("a(2,)"));
  set_gradient_checks(false);
}

TEST_CASE("graph: backward announces each leaf once, as soon as its gradient is complete") {
  // w1 is used at both ends of the graph (first matmul and the loss), so it is complete only
  // at the end; w2 (second matmul) long before; `unused` takes no part and is never announced.
  const Tensor x = random_uniform({3, 4}, 140);
  Var w1 = Var::parameter(random_uniform({4, 5}, 141)), w2 = Var::parameter(random_uniform({5, 2}, 142));
  Var unused = Var::parameter(random_uniform({2}, 143));
  auto loss_of = [&]() { return sum(gelu(matmul(gelu(matmul(Var(x), w1)), w2))) + sum(w1 * w1); };

  Var loss = loss_of();
  int64_t nodes = 0;
  for_each_node(loss, [&](const VarImpl&, const Node&) { ++nodes; });
  std::vector<std::pair<VarImpl*, int64_t>> announced;  // (leaf, calls before it)
  std::vector<Tensor> at_announcement;
  int64_t calls = 0;
  loss.backward([&](const std::vector<VarImpl*>& leaves) {
    for (VarImpl* leaf : leaves) {
      announced.push_back({leaf, calls});
      at_announcement.push_back(leaf->grad.clone());
    }
    ++calls;
  });
  CHECK(calls == nodes);  // once after every node
  REQUIRE(announced.size() == 2);
  CHECK(announced[0].first == w2.impl());
  CHECK(announced[1].first == w1.impl());
  CHECK(announced[0].second < announced[1].second);
  CHECK(announced[0].second < nodes - 1);  // before the pass ended: there is something to overlap
  CHECK_FALSE(unused.grad().defined());
  // What was announced is the final gradient, equal to a plain backward's bit for bit.
  const Tensor g1 = w1.grad().clone(), g2 = w2.grad().clone();
  CHECK(max_abs_diff(at_announcement[0], g2) == 0);
  CHECK(max_abs_diff(at_announcement[1], g1) == 0);
  w1.zero_grad();
  w2.zero_grad();
  loss_of().backward();
  CHECK(max_abs_diff(w1.grad(), g1) == 0);
  CHECK(max_abs_diff(w2.grad(), g2) == 0);

  // A root that is itself a leaf has no node after which to announce it: it comes last.
  Var scalar = Var::parameter(Tensor::from({1}, {2}, "scalar"));
  std::vector<VarImpl*> got;
  scalar.backward([&](const std::vector<VarImpl*>& leaves) { got.insert(got.end(), leaves.begin(), leaves.end()); });
  CHECK(got == std::vector<VarImpl*>{scalar.impl()});
}
