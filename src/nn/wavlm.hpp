// WavLM (Chen et al. 2022) inference, as `WavLM.extract_features(wav)[0]` computes it in eval mode
// (docs/wavlm.md): the convolutional front end, the frame LayerNorm and projection, the
// weight-normed position convolution, the transformer with the gated relative position bias,
// and, for pre-LN models (Large), the final LayerNorm. Configured from the checkpoint's `cfg`, so
// Large, Base and Base+ load alike; Microsoft's WavLM-Large.pt ({'cfg', 'model'}) loads as it is.
//
// Inference only: every product runs on the packed-weight GEMM (packed_gemm.hpp), the convs as
// GEMMs over strided windows of time-major activations. The packs are the only copy of the
// matrix weights kept (WavLM-Large's 1.26 GB once; a Module's Linear would keep its weight and
// its pack beside it), which is why this is not a tree of nn Linear modules: there is nothing to
// train here, and the parameters are checked by name and shape against the file instead.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tensor/packed_gemm.hpp"
#include "tensor/tensor.hpp"
#include "tensor/torch_pickle.hpp"

DG_NAMESPACE_BEGIN

struct WavLMConvSpec {
  int64_t dim, kernel, stride;
};

// The fields of upstream's WavLMConfig that inference reads, with upstream's defaults (Base's
// sizes; note max_distance 1280 where Large has 800). Training-only fields are ignored.
struct WavLMConfig {
  std::string extractor_mode = "default";  // "default" (GroupNorm on conv 0) | "layer_norm" (LN after every conv)
  int64_t encoder_layers = 12;
  int64_t encoder_embed_dim = 768;
  int64_t encoder_ffn_embed_dim = 3072;
  int64_t encoder_attention_heads = 12;
  std::string activation_fn = "gelu";
  bool layer_norm_first = false;  // pre-LN encoder + final LayerNorm
  std::vector<WavLMConvSpec> conv_layers = default_conv_layers();
  bool conv_bias = false;
  int64_t conv_pos = 128;
  int64_t conv_pos_groups = 16;
  bool relative_position_embedding = false;
  int64_t num_buckets = 320;
  int64_t max_distance = 1280;
  bool gru_rel_pos = false;

  static std::vector<WavLMConvSpec> default_conv_layers();
  int64_t conv_dim() const { return conv_layers.back().dim; }
  int64_t head_dim() const { return encoder_embed_dim / encoder_attention_heads; }
  // Frames for n samples: L <- floor((L - k)/s) + 1 per conv (0 when too short).
  int64_t frames_for(int64_t samples) const;
  // Output frames per second at 16 kHz: 16000 / the product of the strides (50 for Large).
  double frame_rate() const;
  void validate() const;  // a dg::Error naming the first inconsistent field
};

// upstream's `conv_feature_layers` string, e.g. "[(512,10,5)] + [(512,3,2)] * 4 + [(512,2,2)] * 2":
// bracketed lists of (dim, kernel, stride) tuples, each optionally "* n", joined by "+".
std::vector<WavLMConvSpec> parse_conv_feature_layers(const std::string& text);
// From the checkpoint's cfg dict: known keys overwrite the defaults, unknown keys are ignored, a
// known key of the wrong type is a dg::Error naming it and `what`.
WavLMConfig wavlm_config_from_cfg(const PyValue& cfg, const std::string& what);

// The state_dict upstream's module has for this configuration: names in its order, shapes.
std::vector<std::pair<std::string, Shape>> wavlm_parameter_shapes(const WavLMConfig& c);

// bucket(key − query) of the relative position bias (bidirectional, computed in double).
int64_t wavlm_relative_bucket(int64_t relative, int64_t num_buckets, int64_t max_distance);

// Wall seconds per stage of one extract_features call (dg-bench wavlm prints them).
struct WavLMStageTimes {
  double front_end = 0;      // the conv stack, its LayerNorms and GELUs, the frame LayerNorm and projection
  double position_conv = 0;  // the weight-normed grouped conv, GELU and residual
  double attention = 0;      // LN, q/k/v, gate, scores + bias, softmax, A·V, out_proj, residual, the FFN's LN (all layers)
  double ffn = 0;            // fc1 + GELU, fc2 (all layers; pre-LN, its residual is added with the next LN)
  double total() const { return front_end + position_conv + attention + ffn; }
};

class WavLM {
 public:
  // `get(name)` returns each parameter of wavlm_parameter_shapes() in its shape (called once
  // per name, so a loader can stream them from the file).
  // precision: of the packed products (the convs, projections and FFNs; attention's per-head
  // products, LayerNorm, softmax and GELU stay float32). BF16 packs the weights in bf16 (half the
  // bytes) and rounds the activations to bf16 as each product reads them, where the CPU has
  // AVX512-BF16 (else float32: precision() says which ran).
  WavLM(const WavLMConfig& config, const std::function<Tensor(const std::string&)>& get,
        Precision precision = Precision::Float32);
  ~WavLM();

  // Loads {'cfg', 'model'} (WavLM-Large.pt as Microsoft publishes it; zip or legacy format).
  // Every missing, unexpected or mis-shaped name is reported in one dg::Error.
  static std::unique_ptr<WavLM> load(const std::string& path, Precision precision = Precision::Float32);

  const WavLMConfig& config() const { return config_; }
  Precision precision() const { return precision_; }  // of the packed products, as run on this CPU
  const std::string& source_path() const { return path_; }
  const std::string& sha256() const { return sha256_; }  // of the loaded file ("" if built in memory)
  int64_t weight_bytes() const;                          // what the model holds

  // wav (n samples at 16 kHz, as given: no normalisation) -> (frames_for(n), embed_dim) final
  // features; a dg::Error when n is shorter than the receptive field or a value is not finite.
  // `times`, when given, receives the seconds per stage.
  Tensor extract_features(const real* wav, int64_t n, WavLMStageTimes* times = nullptr) const;

 private:
  struct Weights;
  WavLMConfig config_;
  Precision precision_;
  std::string path_, sha256_;
  std::unique_ptr<Weights> w_;
};

DG_NAMESPACE_END
