// Reverse-mode automatic differentiation over a recorded graph.
//
// A Var is a handle to a value Tensor plus what autograd needs: its gradient, whether it
// wants one, and the Node that produced it. Ops (ops.hpp) compute their value with the tensor
// kernels and, when recording, attach a Node (named by the op) whose backward function
// receives the output's gradient and hands each input's contribution to BackwardContext::add,
// the one place where gradients are summed (the rule is stated there).
//
// The graph is owned by its outputs (a Node holds its inputs), so dropping the last output
// frees the graph. backward() walks it in iterative topological order (no recursion, so deep
// graphs cannot overflow the stack) and releases it as it goes.
#pragma once
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

struct Node;

struct VarImpl {
  Tensor value;
  Tensor grad;                    // undefined until a backward pass reaches this Var
  bool requires_grad = false;
  std::shared_ptr<Node> grad_fn;  // null for leaves and for values computed without recording
};

class Var {
 public:
  Var() = default;
  explicit Var(Tensor value, bool requires_grad = false);
  // A leaf that wants gradients, e.g. a parameter.
  static Var parameter(Tensor value);

  bool defined() const { return impl_ && impl_->value.defined(); }
  const Tensor& value() const { return impl_->value; }
  Tensor& value() { return impl_->value; }
  const Tensor& grad() const { return impl_->grad; }
  Tensor& grad() { return impl_->grad; }
  bool requires_grad() const { return impl_ && impl_->requires_grad; }

  const Shape& shape() const { return impl_->value.shape(); }
  int64_t dim(int axis) const { return impl_->value.dim(axis); }
  int ndim() const { return impl_->value.ndim(); }
  int64_t numel() const { return impl_->value.numel(); }
  const std::string& name() const { return impl_->value.name(); }
  Var& set_name(std::string name) {
    impl_->value.set_name(std::move(name));
    return *this;
  }
  real item() const { return impl_->value.item(); }

  // Backpropagates from this Var: a one-element Var seeds with 1, any other needs `grad_output`
  // of its shape. Gradients of leaves accumulate across calls until zero_grad().
  void backward() const;
  void backward(const Tensor& grad_output) const;
  // The same, announcing each leaf as soon as its gradient is complete (after the last node
  // that adds to it) so that a caller can start using it while the pass goes on: data-parallel
  // training sends a gradient bucket to the other ranks during the rest of the backward pass.
  // `ready` is called after every node, with the leaves that node completed (often none; the
  // call is also a chance to make progress on communication), in an order that depends only on
  // the graph; leaves that no node reached (a root that is a leaf) are announced last. A leaf
  // whose consumers all skipped it is announced with its gradient undefined.
  using LeavesReady = std::function<void(const std::vector<VarImpl*>& leaves)>;
  void backward(const Tensor& grad_output, const LeavesReady& ready) const;
  void backward(const LeavesReady& ready) const;
  void zero_grad();

  // A Var sharing this value but cut off from the graph.
  Var detach() const { return Var(impl_->value, false); }

  VarImpl* impl() const { return impl_.get(); }
  const std::shared_ptr<VarImpl>& shared_impl() const { return impl_; }

 private:
  std::shared_ptr<VarImpl> impl_;
};

// What a backward function sees: the output gradient and a way to add input gradients.
class BackwardContext {
 public:
  BackwardContext(const Tensor& grad_output, const Node& node) : grad_output_(grad_output), node_(node) {}
  const Tensor& grad_output() const { return grad_output_; }
  // Whether input i wants a gradient; skip its computation otherwise.
  bool wants(size_t i) const;
  // THE RULE FOR BACKWARD FUNCTIONS, which every op follows: compute input i's contribution
  // into a buffer of your own, written in full (the tensor kernels that compute gradients
  // overwrite their outputs, never accumulate into memory they are given, so Tensor::empty
  // is enough), and pass it here. add() is the only place contributions are summed: into the
  // input's gradient, so an input used twice, or a leaf whose gradient is kept from an
  // earlier backward(), gets the sum. g must have the input's shape (reduce broadcasts first
  // with sum_to_shape) and must not be modified afterwards (it may become the gradient).
  // tests/autograd/test_op_gradients.cpp checks every op of its table against the rule.
  void add(size_t i, Tensor g) const;

 private:
  const Tensor& grad_output_;
  const Node& node_;
};

using BackwardFn = std::function<void(const BackwardContext&)>;

struct Node {
  const char* op;  // the op's name: graph dumps, op-named backward errors, the op-table coverage test
  std::vector<std::shared_ptr<VarImpl>> inputs;
  BackwardFn backward;
  Node(const char* op, std::vector<std::shared_ptr<VarImpl>> inputs, BackwardFn fn);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  static int64_t live_count();  // Nodes alive now (tests: a no_grad forward leaves none)
};

// The recorded graph behind `root`, each node once, every node before the nodes that computed
// its inputs (the order backward() runs them in): fn(output, node) for each.
void for_each_node(const Var& root, const std::function<void(const VarImpl& output, const Node& node)>& fn);
// One line per node of that graph: its op, output name and shape, and its inputs'.
// backward() prints its graph to stderr when DG_PRINT_GRAPH=1 is set (the first call only).
void print_graph(const Var& root, std::ostream& os);

// Whether backward() checks every gradient contribution for NaN and infinity, naming the op
// that produced it (off by default: one more pass over each gradient; DG_CHECK_GRADIENTS=1
// turns it on at start-up).
bool gradient_checks();
void set_gradient_checks(bool on);

// Gradient recording on/off for this thread (on by default).
bool grad_enabled();
class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// The one way ops attach themselves to the graph. When recording is off or no input wants a
// gradient, `fn` (and everything it captured: saved activations) is dropped right here.
Var record(Tensor value, const char* op, std::initializer_list<const Var*> inputs, BackwardFn fn);
Var record(Tensor value, const char* op, const std::vector<Var>& inputs, BackwardFn fn);

DG_NAMESPACE_END
