#include "autograd/var.hpp"

#include <atomic>
#include <unordered_set>

#include "tensor/broadcast.hpp"

DG_NAMESPACE_BEGIN

namespace {
thread_local bool t_grad_enabled = true;
std::atomic<int64_t> g_live_nodes{0};

void accumulate(VarImpl& v, Tensor g) {
  DG_CHECK(g.shape() == v.value.shape(), "gradient of shape ", g.shape().str(), " for ", v.value.describe());
  if (!v.grad.defined()) {
    v.grad = std::move(g);
  } else {
    // Out of place: the first contribution may alias another tensor (add passes its output
    // gradient straight through), so it is never written to.
    v.grad = binary(BinaryOp::Add, v.grad, g);
  }
  v.grad.set_name(v.value.name() + ".grad");
}

bool any_wants_grad(const std::vector<std::shared_ptr<VarImpl>>& inputs) {
  for (const auto& in : inputs)
    if (in && in->requires_grad) return true;
  return false;
}
}  // namespace

Var::Var(Tensor value, bool requires_grad) : impl_(std::make_shared<VarImpl>()) {
  impl_->value = std::move(value);
  impl_->requires_grad = requires_grad;
}

Var Var::parameter(Tensor value) { return Var(std::move(value), true); }

void Var::zero_grad() {
  if (impl_) impl_->grad = Tensor();
}

void Var::backward() const {
  DG_CHECK(defined() && numel() == 1, "backward() without an argument needs a one-element output, got ",
           value().describe(), "; pass grad_output");
  backward(Tensor::full(shape(), 1, name() + ".grad"));
}

void Var::backward(const Tensor& grad_output) const {
  DG_CHECK(defined(), "backward() on an undefined Var");
  DG_CHECK(grad_output.shape() == shape(), "backward(): grad_output ", grad_output.describe(), " does not match ",
           value().describe());
  DG_CHECK(requires_grad(), "backward() on ", value().describe(),
           ", which does not require grad (computed under no_grad, or from constants only)");

  // Iterative post-order DFS: `order` lists every VarImpl reachable through grad_fn, each
  // after all the Vars computed from it. It holds shared_ptrs because releasing a Node below
  // may drop the last other reference to an intermediate.
  std::vector<std::shared_ptr<VarImpl>> order;
  std::unordered_set<VarImpl*> seen;
  std::vector<std::pair<std::shared_ptr<VarImpl>, size_t>> stack{{impl_, 0}};
  seen.insert(impl_.get());
  while (!stack.empty()) {
    auto& [v, next] = stack.back();
    Node* node = v->grad_fn.get();
    if (node && next < node->inputs.size()) {
      const std::shared_ptr<VarImpl>& in = node->inputs[next++];
      if (in->requires_grad && seen.insert(in.get()).second) stack.push_back({in, 0});
    } else {
      order.push_back(std::move(v));
      stack.pop_back();
    }
  }

  accumulate(*impl_, grad_output);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    VarImpl* v = it->get();
    std::shared_ptr<Node> node = std::move(v->grad_fn);  // releases the graph as we go
    if (!node) continue;                                 // a leaf: keep its gradient
    if (v->grad.defined() && node->backward) {
      BackwardContext ctx(v->grad, node->inputs);
      node->backward(ctx);
    }
    v->grad = Tensor();  // an intermediate: its gradient is no longer needed
  }
}

void BackwardContext::add(size_t i, Tensor g) const {
  if (inputs_[i]->requires_grad) accumulate(*inputs_[i], std::move(g));
}

Node::Node(const char* op_, std::vector<std::shared_ptr<VarImpl>> inputs_, BackwardFn fn)
    : op(op_), inputs(std::move(inputs_)), backward(std::move(fn)) {
  g_live_nodes.fetch_add(1);
}
Node::~Node() { g_live_nodes.fetch_sub(1); }
int64_t Node::live_count() { return g_live_nodes.load(); }

bool grad_enabled() { return t_grad_enabled; }
NoGradGuard::NoGradGuard() : previous_(t_grad_enabled) { t_grad_enabled = false; }
NoGradGuard::~NoGradGuard() { t_grad_enabled = previous_; }

Var record(Tensor value, const char* op, const std::vector<Var>& inputs, BackwardFn fn) {
  std::vector<std::shared_ptr<VarImpl>> impls;
  impls.reserve(inputs.size());
  for (const Var& v : inputs) impls.push_back(v.shared_impl());
  if (!t_grad_enabled || !any_wants_grad(impls)) return Var(std::move(value), false);
  Var out(std::move(value), true);
  out.impl()->grad_fn = std::make_shared<Node>(op, std::move(impls), std::move(fn));
  return out;
}

Var record(Tensor value, const char* op, std::initializer_list<const Var*> inputs, BackwardFn fn) {
  std::vector<Var> v;
  v.reserve(inputs.size());
  for (const Var* p : inputs) v.push_back(*p);
  return record(std::move(value), op, v, std::move(fn));
}

DG_NAMESPACE_END
