#include "nn/layers.hpp"

#include "autograd/ops.hpp"
#include "nn/init.hpp"

DG_NAMESPACE_BEGIN

Linear::Linear(int64_t in, int64_t out, Generator& init, bool has_bias) : in_(in), out_(out) {
  Tensor w = Tensor::empty(Shape{out, in});  // (out, in)
  linear_weight_init(w, init);
  weight = register_parameter("weight", w);
  if (has_bias) {
    Tensor b = Tensor::empty(Shape{out});  // (out,)
    linear_bias_init(b, in, init);
    bias = register_parameter("bias", b);
  }
}

Var Linear::forward(const Var& x) const { return linear(x, weight, bias); }

LayerNorm::LayerNorm(int64_t width, double eps) : eps_(eps) {
  weight = register_parameter("weight", Tensor::full(Shape{width}, 1));  // (C,)
  bias = register_parameter("bias", Tensor::zeros(Shape{width}));        // (C,)
}

Var LayerNorm::forward(const Var& x) const { return layer_norm(x, weight, bias, eps_); }

Var Dropout::forward(const Var& x, Generator& gen) const { return dropout(x, p_, training(), gen); }

DG_NAMESPACE_END
