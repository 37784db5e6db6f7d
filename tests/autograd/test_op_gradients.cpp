// The op table: every differentiable op's gradient cases (shapes, attributes, tolerance), run
// by the one gradient check (common/gradcheck.hpp), in double precision, at 1 and 2 threads
// (the area runs at both). Each case also checks the rule for backward functions stated at
// BackwardContext::add (autograd/var.hpp). Coverage is enforced as in ggml's test-backend-ops
// and PyTorch's OpInfo: a full denoiser forward and backward in training mode may use only
// ops that have rows here.
//
// Adding an op: give it a row (its Node::op name, what varies, inputs, f, tolerance). Inputs
// are seeded from the op name and label, so adding a row never changes the others.
#include <catch2/catch.hpp>
#include <cfloat>
#include <map>
#include <set>
#include <sstream>

#include "autograd/ops.hpp"
#include "autograd/ops_attention.hpp"
#include "autograd/ops_fused.hpp"
#include "common/gradcheck.hpp"
#include "common/test_configs.hpp"
#include "nn/denoiser.hpp"
#include "tensor/broadcast.hpp"
#include "tensor/storage_poison.hpp"

using namespace dg;
using dgtest::random_uniform;

namespace {

using Vars = std::vector<Var>;

struct Input {
  Shape shape;
  double lo = -1, hi = 1;  // uniform values in [lo, hi)
};

struct OpCase {
  const char* op;     // the Node::op this row covers (its graph must contain it)
  std::string label;  // the attributes that vary
  std::vector<Input> inputs;
  std::function<Var(const Vars&)> f;
  double tol = 1e-6;  // worst relative error (see gradcheck)
};

Var smooth_l1_case(const Var& pred, double beta) {
  // Targets 0 and 3 alternate: with pred in [−0.4, 0.4) the differences lie in both the
  // quadratic and the linear part, at least 0.1 from the kink at β ∈ {0.5, 1}.
  Tensor target = Tensor::zeros(pred.shape(), "target");
  for (int64_t i = 0; i < target.numel(); i += 2) target[i] = 3;
  return smooth_l1_loss(pred, target, beta);
}

Tensor causal_mask(int64_t n) {
  Tensor mask = Tensor::zeros({n, n}, "causal");
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = i + 1; j < n; ++j) mask[i * n + j] = -FLT_MAX;
  return mask;
}

std::vector<OpCase> op_table() {
  std::vector<OpCase> t = {
      // ---- arithmetic with broadcasting ----
      {"add", "(2,3,4) + (3,1)", {{{2, 3, 4}}, {{3, 1}}}, [](const Vars& v) { return v[0] + v[1]; }},
      {"sub", "(3,1) - (2,3,4)", {{{2, 3, 4}}, {{3, 1}}}, [](const Vars& v) { return v[1] - v[0]; }},
      {"mul", "(2,3,4) * (3,1)", {{{2, 3, 4}}, {{3, 1}}}, [](const Vars& v) { return v[0] * v[1]; }},
      {"div", "(2,3,4) / (4,)", {{{2, 3, 4}}, {{4}, 0.5, 2}}, [](const Vars& v) { return v[0] / v[1]; }},
      {"div", "(3,1) / (2,1,4)", {{{2, 1, 4}, 0.5, 2}, {{3, 1}}}, [](const Vars& v) { return v[1] / v[0]; }},
      {"add_scalar", "x + 1", {{{3, 5}}}, [](const Vars& v) { return v[0] + 1.0; }},
      {"mul_scalar", "2.5 x, neg", {{{3, 5}}}, [](const Vars& v) { return -(v[0] * 2.5); }},
      // ---- products ----
      {"linear", "with bias", {{{2, 3, 5}}, {{4, 5}}, {{4}}}, [](const Vars& v) { return linear(v[0], v[1], v[2]); }},
      {"linear", "without bias", {{{2, 3, 5}}, {{4, 5}}}, [](const Vars& v) { return linear(v[0], v[1], Var()); }},
      // ---- reductions ----
      {"sum", "all", {{{2, 3, 4}}}, [](const Vars& v) { return sum(v[0]); }},
      {"sum", "mean of all", {{{2, 3, 4}}}, [](const Vars& v) { return mean(v[0]); }},
      // ---- layout ----
      {"reshape", "(2,3,4) -> (4,-1)", {{{2, 3, 4}}}, [](const Vars& v) { return reshape(v[0], {4, -1}); }},
      {"permute", "(2,0,1)", {{{2, 3, 4}}}, [](const Vars& v) { return permute(v[0], {2, 0, 1}); }},
      {"permute", "transpose 0 2", {{{2, 3, 4}}}, [](const Vars& v) { return transpose(v[0], 0, 2); }},
      {"gather_rows", "repeated indices", {{{5, 3}}}, [](const Vars& v) { return gather_rows(v[0], {4, 0, 4, 2, 4}); }},
      // ---- neural-network primitives ----
      {"softmax", "plain", {{{2, 2, 4, 4}, -3, 3}}, [](const Vars& v) { return softmax(v[0]); }},
      {"softmax", "causal -FLT_MAX mask", {{{2, 2, 4, 4}, -3, 3}},
       [](const Vars& v) { return softmax(v[0], causal_mask(4)); }},
      {"layer_norm", "input, weight, bias", {{{3, 2, 6}}, {{6}, 0.5, 1.5}, {{6}}},
       [](const Vars& v) { return layer_norm(v[0], v[1], v[2], 1e-5); }},
      {"gelu", "erf form", {{{4, 5}, -3, 3}}, [](const Vars& v) { return gelu(v[0]); }},
      {"silu", "", {{{4, 5}, -3, 3}}, [](const Vars& v) { return silu(v[0]); }},
      {"dropout", "p 0.3, training", {{{6, 7}}},
       [](const Vars& v) {
         Generator g(5);  // the same mask every evaluation
         return dropout(v[0], 0.3, true, g);
       }},
      // ---- losses ----
      {"mse_loss", "", {{{3, 8}, -2, 2}}, [](const Vars& v) { return mse_loss(v[0], Tensor::zeros({3, 8})); }},
      // ---- fused attention and rotary ----
      {"rotary", "2 heads, pos0 1", {{{2, 3, 8}}}, [](const Vars& v) { return rotary(v[0], 2, 1); }},
      {"self_attention", "2 heads, eval", {{{2, 5, 12}}},
       [](const Vars& v) {
         Generator g(3);
         return packed_self_attention(v[0], 2, 0.0, false, g);
       }},
      {"self_attention", "2 heads, dropout 0.3", {{{2, 5, 12}}},
       [](const Vars& v) {
         Generator g(3);
         return packed_self_attention(v[0], 2, 0.3, true, g);
       }},
      {"local_attention", "2 heads, window 11, M 22, dropout 0.2", {{{2, 22, 4}}},
       [](const Vars& v) {
         Generator g(4);
         return local_self_attention(v[0], 2, 11, 0.2, true, g);
       }},
      {"local_attention", "1 head, window 11, M 33, eval", {{{1, 33, 4}}},
       [](const Vars& v) {
         Generator g(4);
         return local_self_attention(v[0], 1, 11, 0.1, false, g);
       }},
      // ---- fused transformer-layer ops ----
      {"linear_dropout_add_layer_norm", "dropout 0.3", {{{2, 3, 6}}, {{2, 3, 5}}, {{6, 5}}, {{6}}, {{6}}, {{6}}},
       [](const Vars& v) {
         Generator g(11);
         return linear_dropout_add_layer_norm(v[0], v[1], v[2], v[3], v[4], v[5], 0.3, true, g);
       }},
      {"feed_forward_block", "dropouts 0.3 and 0.2",
       {{{2, 3, 6}}, {{10, 6}}, {{10}}, {{6, 10}}, {{6}}, {{6}}, {{6}}},
       [](const Vars& v) {
         Generator g(12);
         return feed_forward_block(v[0], v[1], v[2], v[3], v[4], v[5], v[6], 0.3, 0.2, true, g);
       }},
  };
  // matmul: 2-D, batched, and a shared right operand, with every transpose combination.
  for (int ta = 0; ta < 2; ++ta)
    for (int tb = 0; tb < 2; ++tb) {
      const std::string tr = std::string(ta ? " aT" : "") + (tb ? " bT" : "");
      const Shape a2 = ta ? Shape{4, 3} : Shape{3, 4}, b2 = tb ? Shape{5, 4} : Shape{4, 5};  // op: (3,4)·(4,5)
      const Shape a4 = ta ? Shape{2, 3, 4, 3} : Shape{2, 3, 3, 4}, b4 = tb ? Shape{2, 3, 5, 4} : Shape{2, 3, 4, 5};
      auto f = [ta, tb](const Vars& v) { return matmul(v[0], v[1], ta, tb); };
      t.push_back({"matmul", "2-D" + tr, {{a2}, {b2}}, f});
      t.push_back({"matmul", "batched" + tr, {{a4}, {b4}}, f});
      t.push_back({"matmul", "batched, shared b" + tr, {{a4}, {b2}}, f});
    }
  for (int axis = -3; axis < 3; ++axis) {
    t.push_back({"sum_axis", "axis " + std::to_string(axis), {{{2, 3, 4}}}, [axis](const Vars& v) { return sum(v[0], axis); }});
    t.push_back({"sum_axis", "mean, keepdim, axis " + std::to_string(axis), {{{2, 3, 4}}},
                 [axis](const Vars& v) { return mean(v[0], axis, true); }});
  }
  for (int axis = 0; axis < 3; ++axis) {
    t.push_back({"concat", "a b a on axis " + std::to_string(axis), {{{2, 3, 4}}, {{2, 3, 4}}},
                 [axis](const Vars& v) { return concat({v[0], v[1], v[0]}, axis); }});
    t.push_back({"narrow", "axis " + std::to_string(axis), {{{2, 3, 4}}},
                 [axis](const Vars& v) { return narrow(v[0], axis, 1, 1); }});
  }
  for (double beta : {1.0, 0.5})
    t.push_back({"smooth_l1_loss", "beta " + std::to_string(beta).substr(0, 3), {{{3, 8}, -0.4, 0.4}},
                 [beta](const Vars& v) { return smooth_l1_case(v[0], beta); }});
  return t;
}

// FNV-1a of the row's name: its inputs' seeds do not depend on the other rows.
uint64_t row_seed(const OpCase& c) {
  uint64_t h = 1469598103934665603ull;
  for (char ch : std::string(c.op) + "/" + c.label) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  return h;
}

std::vector<Tensor> row_inputs(const OpCase& c) {
  std::vector<Tensor> in;
  for (size_t k = 0; k < c.inputs.size(); ++k)
    in.push_back(random_uniform(c.inputs[k].shape, row_seed(c) + k, c.inputs[k].lo, c.inputs[k].hi));
  return in;
}

std::string row_name(const OpCase& c) {
  std::ostringstream os;
  os << c.op << " [" << c.label << "] inputs";
  for (const Input& in : c.inputs) os << ' ' << in.shape.str();
  return os.str();
}

std::set<std::string> graph_ops(const Var& root) {
  std::set<std::string> ops;
  for_each_node(root, [&](const VarImpl&, const Node& node) { ops.insert(node.op); });
  return ops;
}

// The inputs' gradients of Σ f(v) ⊙ w, from leaves that start with `prefill` as their gradient
// (undefined: none). `uses` copies of f are summed, so each input feeds `uses` graphs.
std::vector<Tensor> input_gradients(const OpCase& c, const std::vector<Tensor>& inputs, const std::vector<Tensor>& prefill,
                                    int uses) {
  Vars v;
  for (size_t k = 0; k < inputs.size(); ++k) {
    v.push_back(Var::parameter(inputs[k].clone()));
    if (!prefill.empty()) v.back().grad() = prefill[k].clone();
  }
  Var out = c.f(v);
  for (int u = 1; u < uses; ++u) out = out + c.f(v);
  out.backward(random_uniform(out.shape(), 7));
  std::vector<Tensor> g;
  for (const Var& x : v) g.push_back(x.grad());
  return g;
}

double max_rel_diff(const Tensor& a, const Tensor& b) {
  REQUIRE(a.shape() == b.shape());
  double m = 0;
  for (int64_t i = 0; i < a.numel(); ++i) {
    const double d = std::abs(a[i] - b[i]) / std::max({std::abs(a[i]), std::abs(b[i]), 1e-300});
    if (!(d <= m)) m = d;  // NaN wins
  }
  return m;
}

// Restores Storage poisoning on scope exit, also when a check throws.
struct PoisonGuard {
  PoisonGuard() { set_storage_poison(true); }
  ~PoisonGuard() { set_storage_poison(false); }
};

}  // namespace

TEST_CASE("op table: every row's gradients against central differences") {
  for (const OpCase& c : op_table()) {
    INFO(row_name(c));
    const std::vector<Tensor> in = row_inputs(c);
    CHECK_GRADIENTS(c.f, in, c.tol);
    // The row tests what it says: its graph contains its op.
    Vars v;
    for (const Tensor& t : in) v.push_back(Var::parameter(t.clone()));
    CHECK(graph_ops(c.f(v)).count(c.op) == 1);
  }
}

TEST_CASE("op table: every row follows the rule for backward functions") {
  // The rule (BackwardContext::add): contributions go to add(), which sums them; kernels
  // overwrite the buffers they are given.
  for (const OpCase& c : op_table()) {
    INFO(row_name(c));
    const std::vector<Tensor> in = row_inputs(c);
    const std::vector<Tensor> once = input_gradients(c, in, {}, 1);
    // An input used by two graphs gets the sum of both gradients.
    const std::vector<Tensor> twice = input_gradients(c, in, {}, 2);
    // A gradient already held (a leaf across backward() calls) is accumulated into.
    const std::vector<Tensor> prefilled = input_gradients(c, in, once, 1);
    // Buffers filled with NaN when allocated: an op that reads memory it never wrote (say, an
    // accumulating kernel into Tensor::empty) gives NaN here.
    std::vector<Tensor> poisoned;
    {
      PoisonGuard poison;
      poisoned = input_gradients(c, in, {}, 1);
    }
    for (size_t k = 0; k < in.size(); ++k) {
      INFO("input " << k);
      REQUIRE(once[k].defined());
      const Tensor doubled = binary_scalar(BinaryOp::Mul, once[k], 2);
      CHECK(max_rel_diff(twice[k], doubled) < 1e-12);
      CHECK(max_rel_diff(prefilled[k], doubled) < 1e-12);
      CHECK(max_rel_diff(poisoned[k], once[k]) == 0);
    }
  }
}

TEST_CASE("op table: covers every op of a training-mode denoiser forward and backward") {
  // Every optional feature the shipped configs use: the text path, local_residual, the seed
  // frames, style and seed masking (explicit masks with drops), dropout; then the training loss.
  DenoiserConfig c = dgtest::gradcheck_config(5);
  c.local_residual = true;
  c.dropout = 0.1;
  Generator init(3);
  Denoiser model(c, init);
  model.train();
  DenoiserInput in = dgtest::random_input(c, 3, 41);
  in.style_keep = Tensor::from(Shape{3}, {1, 0, 1});
  in.seed_keep = Tensor::from(Shape{3}, {0, 1, 1});
  Generator g(9);
  const Var loss = smooth_l1_loss(model.forward(in, g), in.x_t, 1.0);

  std::set<std::string> tabled;
  for (const OpCase& row : op_table()) tabled.insert(row.op);
  std::map<std::string, int64_t> used;
  for_each_node(loss, [&](const VarImpl&, const Node& node) { ++used[node.op]; });
  CHECK(used.size() >= 8);  // the walk saw the model, not just the loss
  for (const auto& [op, count] : used) {
    INFO("op " << op << " (" << count << " nodes) has no row in the op table");
    CHECK(tabled.count(op) == 1);
  }
  // The graph is what backward() runs: it completes and reaches the parameters.
  loss.backward();
  for (const auto& [name, p] : model.named_parameters()) {
    INFO(name);
    CHECK(p.grad().defined());
  }
}
