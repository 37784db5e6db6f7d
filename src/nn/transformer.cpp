#include "nn/transformer.hpp"

#include "autograd/ops.hpp"
#include "autograd/ops_attention.hpp"
#include "autograd/ops_fused.hpp"
#include "nn/init.hpp"

DG_NAMESPACE_BEGIN

MultiheadAttention::MultiheadAttention(int64_t width, int64_t heads, double dropout, Generator& init)
    : out_proj(width, width, init), heads_(heads), dropout_(dropout) {
  DG_CHECK(heads > 0 && width % heads == 0, "attention width ", width, " does not split into ", heads, " heads");
  Tensor w = Tensor::empty(Shape{3 * width, width});  // (3C, C) rows q | k | v
  xavier_uniform_init(w, init);
  in_proj_weight = register_parameter("in_proj_weight", w);
  in_proj_bias = register_parameter("in_proj_bias", Tensor::zeros(Shape{3 * width}));  // (3C,)
  out_proj.bias.value().fill(0);  // PyTorch zeroes out_proj.bias in _reset_parameters
  register_module("out_proj", out_proj);
}

Var MultiheadAttention::attend(const Var& x, Generator& gen) const {
  Var qkv = linear(x, in_proj_weight, in_proj_bias);                    // (B, L, 3C)
  return packed_self_attention(qkv, heads_, dropout_, training(), gen);  // (B, L, C)
}

Var MultiheadAttention::forward(const Var& x, Generator& gen) const { return out_proj.forward(attend(x, gen)); }

TransformerEncoderLayer::TransformerEncoderLayer(int64_t width, int64_t heads, int64_t ff_size, double p,
                                                 Generator& init)
    : self_attn(width, heads, p, init),
      linear1(width, ff_size, init),
      linear2(ff_size, width, init),
      norm1(width),
      norm2(width),
      dropout(p),
      dropout1(p),
      dropout2(p) {
  register_module("self_attn", self_attn);
  register_module("linear1", linear1);
  register_module("dropout", dropout);
  register_module("linear2", linear2);
  register_module("norm1", norm1);
  register_module("norm2", norm2);
  register_module("dropout1", dropout1);
  register_module("dropout2", dropout2);
}

Var TransformerEncoderLayer::forward(const Var& x, Generator& gen) const {
  // The fused form of forward_composed(): same arithmetic, dropout masks regenerated in the
  // backward pass instead of stored.
  const bool t = training();
  Var heads = self_attn.attend(x, gen);  // (B, L, C) before out_proj
  Var s = linear_dropout_add_layer_norm(x, heads, self_attn.out_proj.weight, self_attn.out_proj.bias, norm1.weight,
                                        norm1.bias, dropout1.p(), t, gen);  // (B, L, C)
  return feed_forward_block(s, linear1.weight, linear1.bias, linear2.weight, linear2.bias, norm2.weight, norm2.bias,
                            dropout.p(), dropout2.p(), t, gen);  // (B, L, C)
}

bool TransformerEncoderLayer::inference_weights(EncoderLayerWeights& w) const {
  auto v = [](const Var& p) { return p.value().data(); };
  w = {v(self_attn.in_proj_bias), v(self_attn.out_proj.bias), v(linear1.bias), v(linear2.bias),
       v(norm1.weight),           v(norm1.bias),                v(norm2.weight), v(norm2.bias)};
  w.in_proj = self_attn.in_proj_weight.value().packed();
  w.out_proj = self_attn.out_proj.weight.value().packed();
  w.linear1 = linear1.weight.value().packed();
  w.linear2 = linear2.weight.value().packed();
  return w.in_proj && w.out_proj && w.linear1 && w.linear2;
}

Var encoder_forward(const std::vector<std::unique_ptr<TransformerEncoderLayer>>& layers, const Var& x,
                    Generator& gen) {
  auto layer_by_layer = [&] {
    Var s = x;
    for (const auto& layer : layers) s = layer->forward(s, gen);
    return s;
  };
  if (grad_enabled() || x.ndim() != 3 || layers.empty()) return layer_by_layer();
  std::vector<EncoderLayerWeights> weights(layers.size());
  for (size_t l = 0; l < layers.size(); ++l)
    if (layers[l]->training() || !layers[l]->inference_weights(weights[l])) return layer_by_layer();
  const TransformerEncoderLayer& first = *layers.front();
  const EncoderShape shape{x.dim(0), x.dim(1), x.dim(2), first.self_attn.heads(), first.linear1.out_features(),
                           first.norm1.eps()};
  Tensor out = x.value().clone("encoder");  // (B, L, C), overwritten in place
  encoder_inference(shape, weights, out.data());
  return Var(out);
}

Var TransformerEncoderLayer::forward_composed(const Var& x, Generator& gen) const {
  Var a = self_attn.forward(x, gen);                                      // (B, L, C)
  Var s = norm1.forward(x + dropout1.forward(a, gen));                     // (B, L, C)
  Var h = dropout.forward(gelu(linear1.forward(s)), gen);                  // (B, L, F)
  return norm2.forward(s + dropout2.forward(linear2.forward(h), gen));     // (B, L, C)
}

DG_NAMESPACE_END
