#include "autograd/var.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <unordered_map>
#include <unordered_set>

#include "tensor/broadcast.hpp"

DG_NAMESPACE_BEGIN

namespace {
thread_local bool t_grad_enabled = true;
std::atomic<int64_t> g_live_nodes{0};

bool env_on(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::string(v) != "0";
}
std::atomic<bool> g_check_gradients{env_on("DG_CHECK_GRADIENTS")};

// Sums a contribution into v's gradient (BackwardContext::add is the only caller; see the rule
// there). `op` names the op whose backward produced it, for the errors.
void accumulate(VarImpl& v, Tensor g, const char* op) {
  DG_CHECK(g.shape() == v.value.shape(), "backward of ", op, ": gradient of shape ", g.shape().str(), " for ",
           v.value.describe());
  if (g_check_gradients.load(std::memory_order_relaxed)) {
    const real* p = g.data();
    for (int64_t i = 0; i < g.numel(); ++i)
      DG_CHECK(std::isfinite(p[i]), "backward of ", op, ": non-finite gradient ", p[i], " at element ", i, " for ",
               v.value.describe());
  }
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

// Iterative post-order DFS from `root`: every VarImpl reachable through grad_fn that wants a
// gradient, each after all the Vars computed from it when read back to front. shared_ptrs,
// because releasing a Node in backward() may drop the last other reference to an intermediate.
std::vector<std::shared_ptr<VarImpl>> post_order(const std::shared_ptr<VarImpl>& root) {
  std::vector<std::shared_ptr<VarImpl>> order;
  std::unordered_set<VarImpl*> seen;
  std::vector<std::pair<std::shared_ptr<VarImpl>, size_t>> stack{{root, 0}};
  seen.insert(root.get());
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
  return order;
}

// [k] = the leaves whose last consumer is node k of `run` (backward's order), each list in the
// order of the graph, so that the announcements are the same on every rank.
std::vector<std::vector<VarImpl*>> leaves_completed_after(const std::vector<VarImpl*>& run) {
  std::unordered_map<VarImpl*, size_t> last;  // leaf -> index of its last consumer in run
  for (size_t k = 0; k < run.size(); ++k)
    if (const Node* node = run[k]->grad_fn.get())
      for (const auto& in : node->inputs)
        if (in->requires_grad && !in->grad_fn) last[in.get()] = k;
  std::vector<std::vector<VarImpl*>> completed(run.size());
  for (size_t k = 0; k < run.size(); ++k)
    if (const Node* node = run[k]->grad_fn.get())
      for (const auto& in : node->inputs) {
        auto found = last.find(in.get());
        if (found != last.end() && found->second == k) {
          completed[k].push_back(in.get());
          last.erase(found);  // an input listed twice is announced once
        }
      }
  return completed;
}

void run_node(const VarImpl& v, const Node& node) {
  BackwardContext ctx(v.grad, node);
  try {
    node.backward(ctx);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind("backward of ", 0) == 0) throw;  // already names its op
    DG_FAIL("backward of ", node.op, " (output ", v.value.describe(), "): ", what);
  }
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

void Var::backward() const { backward(LeavesReady()); }

void Var::backward(const LeavesReady& ready) const {
  DG_CHECK(defined() && numel() == 1, "backward() without an argument needs a one-element output, got ",
           value().describe(), "; pass grad_output");
  backward(Tensor::full(shape(), 1, name() + ".grad"), ready);
}

void Var::backward(const Tensor& grad_output) const { backward(grad_output, LeavesReady()); }

void Var::backward(const Tensor& grad_output, const LeavesReady& ready) const {
  DG_CHECK(defined(), "backward() on an undefined Var");
  DG_CHECK(grad_output.shape() == shape(), "backward(): grad_output ", grad_output.describe(), " does not match ",
           value().describe());
  DG_CHECK(requires_grad(), "backward() on ", value().describe(),
           ", which does not require grad (computed under no_grad, or from constants only)");

  static const bool print = env_on("DG_PRINT_GRAPH");
  static std::atomic<bool> printed{false};
  if (print && !printed.exchange(true)) print_graph(*this, std::cerr);

  std::vector<std::shared_ptr<VarImpl>> order = post_order(impl_);
  std::vector<std::vector<VarImpl*>> completed;  // (nodes,) with `ready`: leaves done after node k
  if (ready) {
    std::vector<VarImpl*> run;  // the order below
    for (auto it = order.rbegin(); it != order.rend(); ++it) run.push_back(it->get());
    completed = leaves_completed_after(run);
  }
  accumulate(*impl_, grad_output, "backward() (its grad_output)");
  size_t k = 0;
  for (auto it = order.rbegin(); it != order.rend(); ++it, ++k) {
    VarImpl* v = it->get();
    std::shared_ptr<Node> node = std::move(v->grad_fn);  // releases the graph as we go
    if (!node) {  // a leaf: keep its gradient
      if (ready && v == impl_.get()) ready({v});  // the root itself: no node adds to it
      continue;
    }
    if (v->grad.defined() && node->backward) run_node(*v, *node);
    v->grad = Tensor();  // an intermediate: its gradient is no longer needed
    if (ready) ready(completed[k]);
  }
}

bool BackwardContext::wants(size_t i) const { return node_.inputs[i]->requires_grad; }

void BackwardContext::add(size_t i, Tensor g) const {
  if (node_.inputs[i]->requires_grad) accumulate(*node_.inputs[i], std::move(g), node_.op);
}

Node::Node(const char* op_, std::vector<std::shared_ptr<VarImpl>> inputs_, BackwardFn fn)
    : op(op_), inputs(std::move(inputs_)), backward(std::move(fn)) {
  g_live_nodes.fetch_add(1);
}
Node::~Node() { g_live_nodes.fetch_sub(1); }
int64_t Node::live_count() { return g_live_nodes.load(); }

void for_each_node(const Var& root, const std::function<void(const VarImpl& output, const Node& node)>& fn) {
  if (!root.defined() || !root.requires_grad()) return;
  const std::vector<std::shared_ptr<VarImpl>> order = post_order(root.shared_impl());
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if ((*it)->grad_fn) fn(**it, *(*it)->grad_fn);
}

void print_graph(const Var& root, std::ostream& os) {
  int64_t n = 0;
  for_each_node(root, [&](const VarImpl& out, const Node& node) {
    os << std::left << std::setw(32) << node.op << ' ' << out.value.describe() << " <-";
    for (const auto& in : node.inputs)
      os << ' ' << in->value.describe() << (in->grad_fn ? "" : in->requires_grad ? " (leaf)" : " (constant)");
    os << '\n';
    ++n;
  });
  os << n << " nodes\n";
}

bool gradient_checks() { return g_check_gradients.load(); }
void set_gradient_checks(bool on) { g_check_gradients.store(on); }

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
