#include "nn/wavlm.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "tensor/activations.hpp"
#include "tensor/error.hpp"
#include "tensor/gemm.hpp"
#include "tensor/layernorm.hpp"
#include "tensor/name_mismatch.hpp"
#include "tensor/sha256.hpp"
#include "tensor/softmax.hpp"
#include "tensor/threads.hpp"
#include "tensor/torch_file.hpp"

DG_NAMESPACE_BEGIN

// ---- configuration ------------------------------------------------------------------------

std::vector<WavLMConvSpec> WavLMConfig::default_conv_layers() {
  return parse_conv_feature_layers("[(512,10,5)] + [(512,3,2)] * 4 + [(512,2,2)] * 2");
}

int64_t WavLMConfig::frames_for(int64_t samples) const {
  int64_t L = samples;
  for (const auto& c : conv_layers) {
    if (L < c.kernel) return 0;
    L = (L - c.kernel) / c.stride + 1;
  }
  return L;
}

double WavLMConfig::frame_rate() const {
  int64_t hop = 1;
  for (const auto& c : conv_layers) hop *= c.stride;
  return 16000.0 / static_cast<double>(hop);
}

void WavLMConfig::validate() const {
  DG_CHECK(extractor_mode == "default" || extractor_mode == "layer_norm", "WavLM cfg: extractor_mode '", extractor_mode,
           "' (expected 'default' or 'layer_norm')");
  DG_CHECK(activation_fn == "gelu", "WavLM cfg: activation_fn '", activation_fn, "' (only 'gelu' is implemented)");
  DG_CHECK(!conv_layers.empty(), "WavLM cfg: conv_feature_layers is empty");
  for (const auto& c : conv_layers)
    DG_CHECK(c.dim > 0 && c.kernel > 0 && c.stride > 0, "WavLM cfg: conv_feature_layers has a non-positive entry");
  DG_CHECK(encoder_layers > 0 && encoder_embed_dim > 0 && encoder_ffn_embed_dim > 0 && encoder_attention_heads > 0,
           "WavLM cfg: encoder sizes must be positive");
  DG_CHECK(encoder_embed_dim % encoder_attention_heads == 0, "WavLM cfg: encoder_embed_dim ", encoder_embed_dim,
           " is not a multiple of encoder_attention_heads ", encoder_attention_heads);
  DG_CHECK(conv_pos > 0 && conv_pos_groups > 0 && encoder_embed_dim % conv_pos_groups == 0, "WavLM cfg: conv_pos_groups ",
           conv_pos_groups, " does not divide encoder_embed_dim ", encoder_embed_dim);
  DG_CHECK(!relative_position_embedding || (num_buckets >= 4 && num_buckets % 2 == 0 && max_distance > num_buckets / 4),
           "WavLM cfg: num_buckets ", num_buckets, " / max_distance ", max_distance, " do not make a bucket table");
}

std::vector<WavLMConvSpec> parse_conv_feature_layers(const std::string& text) {
  size_t p = 0;
  auto fail = [&](const char* what) -> void {
    DG_FAIL("WavLM cfg: conv_feature_layers '", text, "': ", what, " at character ", p);
  };
  auto skip = [&] {
    while (p < text.size() && std::isspace(static_cast<unsigned char>(text[p]))) ++p;
  };
  auto expect = [&](char c) {
    skip();
    if (p >= text.size() || text[p] != c) fail((std::string("expected '") + c + "'").c_str());
    ++p;
  };
  auto number = [&]() -> int64_t {
    skip();
    const size_t start = p;
    while (p < text.size() && std::isdigit(static_cast<unsigned char>(text[p]))) ++p;
    if (p == start || p - start > 9) fail("expected a number");
    return std::stoll(text.substr(start, p - start));
  };
  std::vector<WavLMConvSpec> out;
  for (;;) {
    expect('[');
    std::vector<WavLMConvSpec> term;
    skip();
    while (p < text.size() && text[p] == '(') {
      ++p;
      WavLMConvSpec c{};
      c.dim = number();
      expect(',');
      c.kernel = number();
      expect(',');
      c.stride = number();
      expect(')');
      term.push_back(c);
      skip();
      if (p < text.size() && text[p] == ',') ++p, skip();
    }
    expect(']');
    skip();
    int64_t repeat = 1;
    if (p < text.size() && text[p] == '*') {
      ++p;
      repeat = number();
      if (repeat > 1000) fail("repeat count too large");
    }
    for (int64_t r = 0; r < repeat; ++r) out.insert(out.end(), term.begin(), term.end());
    skip();
    if (p == text.size()) break;
    expect('+');
  }
  DG_CHECK(!out.empty(), "WavLM cfg: conv_feature_layers '", text, "' describes no layer");
  return out;
}

WavLMConfig wavlm_config_from_cfg(const PyValue& cfg, const std::string& what) {
  DG_CHECK(cfg.kind == PyValue::Kind::Dict, what, ": cfg is ", cfg.describe(), ", not a dict");
  WavLMConfig c;
  auto get = [&](const char* key) { return cfg.get(key); };
  auto integer = [&](const char* key, int64_t& field) {
    if (const PyValue* v = get(key)) {
      DG_CHECK(v->kind == PyValue::Kind::Int, what, ": cfg['", key, "'] is ", v->describe(), ", not an int");
      field = v->i;
    }
  };
  auto boolean = [&](const char* key, bool& field) {
    if (const PyValue* v = get(key)) {
      DG_CHECK(v->kind == PyValue::Kind::Bool || v->kind == PyValue::Kind::Int, what, ": cfg['", key, "'] is ",
               v->describe(), ", not a bool");
      field = v->kind == PyValue::Kind::Bool ? v->b : v->i != 0;
    }
  };
  auto string = [&](const char* key, std::string& field) {
    if (const PyValue* v = get(key)) {
      DG_CHECK(v->kind == PyValue::Kind::String, what, ": cfg['", key, "'] is ", v->describe(), ", not a str");
      field = v->s;
    }
  };
  // One line per cfg key (alike in shape by nature; the readers above hold the checks once).
  string("extractor_mode", c.extractor_mode);
  integer("encoder_layers", c.encoder_layers);
  integer("encoder_embed_dim", c.encoder_embed_dim);
  integer("encoder_ffn_embed_dim", c.encoder_ffn_embed_dim);
  integer("encoder_attention_heads", c.encoder_attention_heads);
  string("activation_fn", c.activation_fn);
  boolean("layer_norm_first", c.layer_norm_first);
  std::string conv;
  string("conv_feature_layers", conv);
  if (!conv.empty()) c.conv_layers = parse_conv_feature_layers(conv);
  boolean("conv_bias", c.conv_bias);
  integer("conv_pos", c.conv_pos);
  integer("conv_pos_groups", c.conv_pos_groups);
  boolean("relative_position_embedding", c.relative_position_embedding);
  integer("num_buckets", c.num_buckets);
  integer("max_distance", c.max_distance);
  boolean("gru_rel_pos", c.gru_rel_pos);
  c.validate();
  return c;
}

std::vector<std::pair<std::string, Shape>> wavlm_parameter_shapes(const WavLMConfig& c) {
  std::vector<std::pair<std::string, Shape>> s;
  const int64_t D = c.encoder_embed_dim, C = c.conv_dim(), H = c.encoder_attention_heads;
  s.emplace_back("mask_emb", Shape{D});
  int64_t in = 1;
  for (size_t i = 0; i < c.conv_layers.size(); ++i) {
    const auto& L = c.conv_layers[i];
    const std::string p = "feature_extractor.conv_layers." + std::to_string(i) + ".";
    s.emplace_back(p + "0.weight", Shape{L.dim, in, L.kernel});
    if (c.conv_bias) s.emplace_back(p + "0.bias", Shape{L.dim});
    if (c.extractor_mode == "layer_norm") {
      s.emplace_back(p + "2.1.weight", Shape{L.dim});
      s.emplace_back(p + "2.1.bias", Shape{L.dim});
    } else if (i == 0) {
      s.emplace_back(p + "2.weight", Shape{L.dim});
      s.emplace_back(p + "2.bias", Shape{L.dim});
    }
    in = L.dim;
  }
  if (C != D) {
    s.emplace_back("post_extract_proj.weight", Shape{D, C});
    s.emplace_back("post_extract_proj.bias", Shape{D});
  }
  s.emplace_back("encoder.pos_conv.0.bias", Shape{D});
  s.emplace_back("encoder.pos_conv.0.weight_g", Shape{1, 1, c.conv_pos});
  s.emplace_back("encoder.pos_conv.0.weight_v", Shape{D, D / c.conv_pos_groups, c.conv_pos});
  for (int64_t l = 0; l < c.encoder_layers; ++l) {
    const std::string p = "encoder.layers." + std::to_string(l) + ".";
    if (c.gru_rel_pos) s.emplace_back(p + "self_attn.grep_a", Shape{1, H, 1, 1});
    if (c.relative_position_embedding && l == 0)
      s.emplace_back(p + "self_attn.relative_attention_bias.weight", Shape{c.num_buckets, H});
    for (const char* proj : {"k_proj", "v_proj", "q_proj", "out_proj"}) {
      s.emplace_back(p + "self_attn." + proj + ".weight", Shape{D, D});
      s.emplace_back(p + "self_attn." + proj + ".bias", Shape{D});
    }
    if (c.gru_rel_pos) {
      s.emplace_back(p + "self_attn.grep_linear.weight", Shape{8, c.head_dim()});
      s.emplace_back(p + "self_attn.grep_linear.bias", Shape{8});
    }
    s.emplace_back(p + "self_attn_layer_norm.weight", Shape{D});
    s.emplace_back(p + "self_attn_layer_norm.bias", Shape{D});
    s.emplace_back(p + "fc1.weight", Shape{c.encoder_ffn_embed_dim, D});
    s.emplace_back(p + "fc1.bias", Shape{c.encoder_ffn_embed_dim});
    s.emplace_back(p + "fc2.weight", Shape{D, c.encoder_ffn_embed_dim});
    s.emplace_back(p + "fc2.bias", Shape{D});
    s.emplace_back(p + "final_layer_norm.weight", Shape{D});
    s.emplace_back(p + "final_layer_norm.bias", Shape{D});
  }
  s.emplace_back("encoder.layer_norm.weight", Shape{D});
  s.emplace_back("encoder.layer_norm.bias", Shape{D});
  s.emplace_back("layer_norm.weight", Shape{C});
  s.emplace_back("layer_norm.bias", Shape{C});
  return s;
}

int64_t wavlm_relative_bucket(int64_t relative, int64_t num_buckets, int64_t max_distance) {
  const int64_t half = num_buckets / 2, exact = half / 2;
  const int64_t base = relative > 0 ? half : 0;
  const int64_t r = relative < 0 ? -relative : relative;
  if (r < exact) return base + r;
  // Upstream evaluates this in float32; in double the buckets agree for every |rel| <= 20,000
  // (the closest call is r = 713 for max_distance 800, 3.7e-5 below an integer).
  const double large = double(exact) + std::log(double(r) / double(exact)) /
                                            std::log(double(max_distance) / double(exact)) * double(half - exact);
  return base + std::min<int64_t>(half - 1, static_cast<int64_t>(large));
}

// ---- weights --------------------------------------------------------------------------------

namespace {
using Pack = std::unique_ptr<PackedMatrix>;

Pack pack(const Tensor& w, Precision precision) {  // (N, K)
  return std::make_unique<PackedMatrix>(w.data(), w.dim(0), w.numel() / w.dim(0), precision);
}

// Row strides of the activations that are a GEMM's A. The micro-kernel reads a tile's 12 rows
// of A at once; rows a multiple of 4 KiB apart (1024 or 4096 floats) all fall in the same L1
// set, more than its ways, and the tile re-fetched A from L2: 64 bytes more per row spreads them
// (+20–25 % on WavLM-Large's products). The padding is zero.
constexpr int64_t kRowPad = 64 / static_cast<int64_t>(sizeof(real));

// A Conv1d weight (out, in, k) as the (out, k·stride) matrix a GEMM over time-major windows
// needs: a window of k consecutive frames, each `stride` ≥ in values apart, is k·stride
// contiguous values; the weight is zero at the frames' padding (stride − in values each).
Pack pack_conv(const Tensor& w, int64_t stride, Precision precision) {
  const int64_t out = w.dim(0), in = w.dim(1), k = w.dim(2);
  std::vector<real> m(static_cast<size_t>(out * k * stride), real(0));  // (out, k, stride)
  for (int64_t o = 0; o < out; ++o)
    for (int64_t i = 0; i < in; ++i)
      for (int64_t t = 0; t < k; ++t) m[(o * k + t) * stride + i] = w.data()[(o * in + i) * k + t];
  return std::make_unique<PackedMatrix>(m.data(), out, k * stride, precision);
}

void gelu_inplace(real* x, int64_t n) { gelu_forward(x, x, n); }

void layer_norm(const real* x, const Tensor& w, const Tensor& b, real* y, int64_t rows) {
  layernorm_forward(x, w.data(), b.data(), y, nullptr, nullptr, rows, w.numel(), 1e-5);
}

// The same from rows of x ldx apart into rows of y ldy apart (padded rows, kRowPad); with
// `then_gelu`, GELU on each row while it is in L1 (the front end's LayerNorm → GELU).
void layer_norm_rows(const real* x, int64_t ldx, const Tensor& w, const Tensor& b, real* y, int64_t ldy,
                     int64_t rows, bool then_gelu = false) {
  const int64_t C = w.numel();
  parallel_for(rows, 6 * C, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      layer_norm(x + r * ldx, w, b, y + r * ldy, 1);
      if (then_gelu) gelu_rows_inplace(y + r * ldy, ldy, 1, C);
    }
  });
}

// The pre-LN residual step in one pass over the rows: x += r (both (rows, C) compact), then
// y = LN(x) into rows ldy apart.
void add_then_layer_norm(real* x, const real* r, const Tensor& w, const Tensor& b, real* y, int64_t ldy,
                         int64_t rows) {
  const int64_t C = w.numel();
  parallel_for(rows, 7 * C, [&](int64_t r0, int64_t r1) {
    for (int64_t i = r0; i < r1; ++i) {
      real* xi = x + i * C;
      const real* ri = r + i * C;
      for (int64_t j = 0; j < C; ++j) xi[j] += ri[j];
      layer_norm(xi, w, b, y + i * ldy, 1);
    }
  });
}

void add_inplace(real* x, const real* y, int64_t n) {
  parallel_for(n, 1, [&](int64_t a, int64_t b) {
    for (int64_t i = a; i < b; ++i) x[i] += y[i];
  });
}
}  // namespace

struct WavLM::Weights {
  struct Conv {
    Pack w;           // (dim, k·in)
    Tensor bias;      // (dim) or undefined
    Tensor norm_w, norm_b;  // LayerNorm (layer_norm mode) or GroupNorm (default mode, conv 0); or undefined
  };
  struct Layer {
    Pack qkv, out, fc1, fc2;  // qkv: q_proj, k_proj, v_proj's rows stacked, (3D, D): one product
    Tensor bqkv, bout, b1, b2;  // bqkv (3D)
    Tensor ln1_w, ln1_b, ln2_w, ln2_b;  // self_attn_layer_norm, final_layer_norm
    Pack grep;                          // grep_linear (8, d); null without gru_rel_pos
    Tensor grep_b, grep_a;              // (8), (1, H, 1, 1); undefined without gru_rel_pos
  };
  std::vector<Conv> convs;
  Tensor feat_ln_w, feat_ln_b;     // layer_norm (C)
  Pack proj;                       // post_extract_proj (D, C), or null when C == D
  Tensor proj_b;
  std::vector<Pack> pos;           // per group: (D/G, K·D/G), weight norm applied
  Tensor pos_b;                    // (D)
  Tensor rel_bias;                 // (num_buckets, H) or undefined
  std::vector<Layer> layers;
  Tensor enc_ln_w, enc_ln_b;       // encoder.layer_norm (D)
  int64_t bytes = 0;
};

WavLM::~WavLM() = default;

WavLM::WavLM(const WavLMConfig& config, const std::function<Tensor(const std::string&)>& get, Precision precision)
    : config_(config), precision_(effective_precision(precision)), w_(std::make_unique<Weights>()) {
  config_.validate();
  const WavLMConfig& c = config_;
  Weights& w = *w_;
  auto keep = [&](const std::string& name) {
    Tensor t = get(name);
    w.bytes += t.numel() * static_cast<int64_t>(sizeof(real));
    return t;
  };
  // A Linear weight, or with frame_stride > 0 a Conv1d weight over frames that far apart.
  auto packed = [&](const std::string& name, int64_t frame_stride) {
    const Tensor t = get(name);
    Pack p = frame_stride > 0 ? pack_conv(t, frame_stride, precision_) : pack(t, precision_);
    w.bytes += p->bytes();
    return p;
  };
  get("mask_emb");  // training only (masked frames); checked, not kept
  for (size_t i = 0; i < c.conv_layers.size(); ++i) {
    const std::string p = "feature_extractor.conv_layers." + std::to_string(i) + ".";
    Weights::Conv cv;
    // The wave (layer 0's input) is frames of one value; the activations are padded (forward).
    cv.w = packed(p + "0.weight", i == 0 ? 1 : c.conv_layers[i - 1].dim + kRowPad);
    if (c.conv_bias) cv.bias = keep(p + "0.bias");
    if (c.extractor_mode == "layer_norm") {
      cv.norm_w = keep(p + "2.1.weight");
      cv.norm_b = keep(p + "2.1.bias");
    } else if (i == 0) {
      cv.norm_w = keep(p + "2.weight");
      cv.norm_b = keep(p + "2.bias");
    }
    w.convs.push_back(std::move(cv));
  }
  const int64_t D = c.encoder_embed_dim, C = c.conv_dim(), H = c.encoder_attention_heads;
  if (C != D) {
    w.proj = packed("post_extract_proj.weight", 0);
    w.proj_b = keep("post_extract_proj.bias");
  }
  // Weight norm over each kernel tap (dim=2): W[o,i,t] = g[t] · V[o,i,t] / ‖V[:,:,t]‖.
  {
    w.pos_b = keep("encoder.pos_conv.0.bias");
    const Tensor g = get("encoder.pos_conv.0.weight_g");  // (1, 1, K)
    Tensor v = get("encoder.pos_conv.0.weight_v");        // (D, D/G, K)
    const int64_t Cg = D / c.conv_pos_groups, K = c.conv_pos;
    std::vector<double> norm(static_cast<size_t>(K), 0.0);
    const real* vp = v.data();
    for (int64_t e = 0; e < v.numel(); ++e) norm[e % K] += double(vp[e]) * vp[e];
    Tensor eff = Tensor::empty(v.shape());  // (D, D/G, K)
    for (int64_t e = 0; e < v.numel(); ++e)
      eff[e] = static_cast<real>(double(g[e % K]) * vp[e] / std::sqrt(norm[e % K]));
    for (int64_t grp = 0; grp < c.conv_pos_groups; ++grp) {
      const Tensor slice = eff.rows(grp * Cg, Cg);  // (Cg, Cg, K): this group's outputs
      w.pos.push_back(pack_conv(slice, Cg, precision_));
      w.bytes += w.pos.back()->bytes();
    }
  }
  for (int64_t l = 0; l < c.encoder_layers; ++l) {
    const std::string p = "encoder.layers." + std::to_string(l) + ".";
    Weights::Layer L;
    if (c.gru_rel_pos) L.grep_a = keep(p + "self_attn.grep_a");
    if (c.relative_position_embedding && l == 0) w.rel_bias = keep(p + "self_attn.relative_attention_bias.weight");
    {
      // One (3D, D) weight for the three projections of the same input: one pass over the rows,
      // one thread hand-off instead of three; every output column is summed as before.
      Tensor wqkv = Tensor::empty(Shape{3 * D, D}), bqkv = Tensor::empty(Shape{3 * D});
      const char* names[] = {"q_proj", "k_proj", "v_proj"};
      for (int i = 0; i < 3; ++i) {
        const Tensor wi = get(p + "self_attn." + names[i] + ".weight"), bi = get(p + "self_attn." + names[i] + ".bias");
        std::copy(wi.data(), wi.data() + D * D, wqkv.data() + i * D * D);
        std::copy(bi.data(), bi.data() + D, bqkv.data() + i * D);
      }
      L.qkv = pack(wqkv, precision_);
      w.bytes += L.qkv->bytes() + bqkv.numel() * static_cast<int64_t>(sizeof(real));
      L.bqkv = bqkv;
    }
    L.out = packed(p + "self_attn.out_proj.weight", 0);
    L.bout = keep(p + "self_attn.out_proj.bias");
    if (c.gru_rel_pos) {
      L.grep = packed(p + "self_attn.grep_linear.weight", 0);
      L.grep_b = keep(p + "self_attn.grep_linear.bias");
    }
    L.ln1_w = keep(p + "self_attn_layer_norm.weight");
    L.ln1_b = keep(p + "self_attn_layer_norm.bias");
    L.fc1 = packed(p + "fc1.weight", 0);
    L.b1 = keep(p + "fc1.bias");
    L.fc2 = packed(p + "fc2.weight", 0);
    L.b2 = keep(p + "fc2.bias");
    L.ln2_w = keep(p + "final_layer_norm.weight");
    L.ln2_b = keep(p + "final_layer_norm.bias");
    w.layers.push_back(std::move(L));
  }
  w.enc_ln_w = keep("encoder.layer_norm.weight");
  w.enc_ln_b = keep("encoder.layer_norm.bias");
  w.feat_ln_w = keep("layer_norm.weight");
  w.feat_ln_b = keep("layer_norm.bias");
  (void)H;
}

int64_t WavLM::weight_bytes() const { return w_->bytes; }

std::unique_ptr<WavLM> WavLM::load(const std::string& path, Precision precision) {
  const TorchFile file(path);
  const PyValue& root = file.root();
  DG_CHECK(root.kind == PyValue::Kind::Dict && root.get("cfg") && root.get("model"), path,
           ": not a WavLM checkpoint (expected a dict with 'cfg' and 'model', as Microsoft's WavLM-Large.pt; got ",
           root.describe(), ")");
  const WavLMConfig config = wavlm_config_from_cfg(*root.get("cfg"), path);
  std::map<std::string, TorchTensorRef> stored;
  std::vector<std::string> order;
  for (auto& [name, ref] : torch_tensor_dict(*root.get("model"), path + ": model")) {
    stored[name] = ref;
    order.push_back(name);
  }
  const auto wanted = wavlm_parameter_shapes(config);
  NameMismatches bad;
  std::set<std::string> known;
  for (const auto& [name, shape] : wanted) {
    known.insert(name);
    auto it = stored.find(name);
    if (it == stored.end()) bad.missing.push_back(name + " " + shape.str());
    else if (Shape(it->second.sizes) != shape)
      bad.misshaped.push_back(name + " (file " + Shape(it->second.sizes).str() + ", model " + shape.str() + ")");
  }
  for (const std::string& name : order)
    if (!known.count(name)) bad.unexpected.push_back(name + " " + Shape(stored[name].sizes).str());
  DG_CHECK(bad.empty(), bad.report(path + ": the WavLM weights do not fit the model its cfg describes (" +
                                   std::to_string(config.encoder_layers) + " layers of " +
                                   std::to_string(config.encoder_embed_dim) + ", extractor_mode " +
                                   config.extractor_mode + "):"));
  auto model = std::make_unique<WavLM>(config, [&](const std::string& name) {
    Tensor t = file.read(stored.at(name), name);
    for (int64_t i = 0; i < t.numel(); ++i)
      DG_CHECK(std::isfinite(t[i]), path, ": ", name, " holds a non-finite value at element ", i,
               " (a damaged download?)");
    return t;
  }, precision);
  model->path_ = path;
  model->sha256_ = file_sha256(path);
  return model;
}

// ---- forward --------------------------------------------------------------------------------

Tensor WavLM::extract_features(const real* wav, int64_t n, WavLMStageTimes* times) const {
  // Adds the seconds since the last lap to one stage of `times`.
  auto last = std::chrono::steady_clock::now();
  auto lap = [&](double WavLMStageTimes::*stage) {
    if (!times) return;
    const auto now = std::chrono::steady_clock::now();
    (*times).*stage += std::chrono::duration<double>(now - last).count();
    last = now;
  };
  const WavLMConfig& c = config_;
  const Weights& w = *w_;
  const int64_t T = c.frames_for(n);
  DG_CHECK(T > 0, "WavLM: ", n, " samples are shorter than the front end's receptive field");
  for (int64_t i = 0; i < n; ++i) DG_CHECK(std::isfinite(wav[i]), "WavLM: input sample ", i, " is not finite");

  // Convolutional front end over time-major activations (L, channels), frames fs = channels +
  // kRowPad apart (zero padding; the wave itself is frames of 1): a conv of kernel k and stride
  // s is a GEMM whose row t reads the k·fs contiguous values from frame s·t on, against a weight
  // that is zero at the padding (pack_conv).
  // Scratch buffers are Tensor::empty: not zeroed (every value read is written first), and from
  // the block cache once large, so a forward does not page-fault fresh memory in.
  Tensor cur, next;
  const real* in = wav;
  int64_t L = n, fin = 1;  // frames in `in`, their stride
  for (size_t i = 0; i < c.conv_layers.size(); ++i) {
    const WavLMConvSpec& s = c.conv_layers[i];
    const Weights::Conv& cv = w.convs[i];
    const int64_t Lout = (L - s.kernel) / s.stride + 1, fs = s.dim + kRowPad;
    next = Tensor::empty(Shape{Lout * fs});  // (Lout, dim) frames fs apart
    parallel_for(Lout, kRowPad, [&](int64_t t0, int64_t t1) {  // the next conv reads the padding: zero it
      for (int64_t t = t0; t < t1; ++t) std::fill_n(next.data() + t * fs + s.dim, kRowPad, real(0));
    });
    gemm_packed(Lout, in, s.stride * fin, *cv.w, cv.bias.defined() ? cv.bias.data() : nullptr, next.data(), fs);
    if (c.extractor_mode == "layer_norm") {
      // Over the channels of each frame, then GELU on the frame (the padding is not touched).
      layer_norm_rows(next.data(), fs, cv.norm_w, cv.norm_b, next.data(), fs, Lout, true);
    } else if (i == 0) {
      // GroupNorm(dim groups, dim channels): each channel over the whole input's time axis.
      // Threads take channel ranges; a channel's sums run in time order whatever the split.
      std::vector<double> mean(s.dim, 0.0), var(s.dim, 0.0);
      parallel_for(s.dim, 3 * Lout, [&](int64_t c0, int64_t c1) {
        for (int64_t t = 0; t < Lout; ++t)
          for (int64_t ch = c0; ch < c1; ++ch) mean[ch] += next[t * fs + ch];
        for (int64_t ch = c0; ch < c1; ++ch) mean[ch] /= double(Lout);
        for (int64_t t = 0; t < Lout; ++t)
          for (int64_t ch = c0; ch < c1; ++ch) {
            const double d = next[t * fs + ch] - mean[ch];
            var[ch] += d * d;
          }
        for (int64_t ch = c0; ch < c1; ++ch) var[ch] = 1.0 / std::sqrt(var[ch] / double(Lout) + 1e-5);
        for (int64_t t = 0; t < Lout; ++t)
          for (int64_t ch = c0; ch < c1; ++ch) {
            real& v = next[t * fs + ch];
            v = static_cast<real>((v - mean[ch]) * var[ch]) * cv.norm_w[ch] + cv.norm_b[ch];
          }
      });
    }
    if (c.extractor_mode != "layer_norm") gelu_inplace(next.data(), Lout * fs);  // GELU(0) = 0: the padding stays zero
    cur = std::move(next);
    in = cur.data();
    L = Lout;
    fin = fs;
  }

  const int64_t D = c.encoder_embed_dim, H = c.encoder_attention_heads, d = c.head_dim();
  layer_norm_rows(cur.data(), fin, w.feat_ln_w, w.feat_ln_b, cur.data(), fin, T);  // (T, C) frames fin apart
  Tensor out = Tensor::empty(Shape{T, D}, "wavlm_features");
  real* x = out.data();  // (T, D), the residual stream
  if (w.proj) gemm_packed(T, cur.data(), fin, *w.proj, w.proj_b.data(), x, D);
  else
    for (int64_t t = 0; t < T; ++t) std::memcpy(x + t * D, cur.data() + t * fin, sizeof(real) * static_cast<size_t>(D));
  cur = Tensor();
  lap(&WavLMStageTimes::front_end);

  // Position convolution: groups of D/G channels, kernel K, zero padding K/2 both sides, the
  // last output dropped for even K; as a GEMM per group over windows of a padded copy, GELU in
  // its epilogue, then added to the group's channels of x. Threads take whole groups (a group
  // reads and writes only its own channels).
  {
    const int64_t G = c.conv_pos_groups, Cg = D / G, K = c.conv_pos, pad = K / 2;
    const int64_t Tp = T + 2 * pad;
    parallel_for(G, T * Cg * K * Cg, [&](int64_t g0, int64_t g1) {
      std::vector<real> xg(static_cast<size_t>(Tp * Cg));  // (T + 2·pad, Cg): one group, zero-padded
      std::vector<real> pos(static_cast<size_t>(T * Cg));  // (T, Cg): GELU(conv) of the group
      for (int64_t g = g0; g < g1; ++g) {
        std::fill(xg.begin(), xg.end(), real(0));
        for (int64_t t = 0; t < T; ++t) std::memcpy(&xg[(t + pad) * Cg], x + t * D + g * Cg, sizeof(real) * Cg);
        gemm_packed(T, xg.data(), Cg, *w.pos[g], w.pos_b.data() + g * Cg, pos.data(), Cg, PackedEpilogue::Gelu);
        for (int64_t t = 0; t < T; ++t)
          for (int64_t e = 0; e < Cg; ++e) x[t * D + g * Cg + e] += pos[t * Cg + e];
      }
    });
  }
  if (!c.layer_norm_first) layer_norm(x, w.enc_ln_w, w.enc_ln_b, x, T);
  lap(&WavLMStageTimes::position_conv);

  // Relative position bias per head as a function of key − query (2T − 1 values per head),
  // shared by every layer; each layer scales row i by its own gate.
  std::vector<real> rel;  // (H, 2T − 1)
  if (w.rel_bias.defined()) {
    rel.resize(static_cast<size_t>(H * (2 * T - 1)));
    for (int64_t r = -(T - 1); r <= T - 1; ++r) {
      const int64_t b = wavlm_relative_bucket(r, c.num_buckets, c.max_distance);
      for (int64_t h = 0; h < H; ++h) rel[h * (2 * T - 1) + r + T - 1] = w.rel_bias[b * H + h];
    }
  }

  const int64_t F = c.encoder_ffn_embed_dim;
  const int64_t ldd = D + kRowPad, ldf = F + kRowPad;
  // The padding columns of these rows are never read (the products read D or F columns).
  Tensor h = Tensor::empty(Shape{T * ldd}), att = Tensor::empty(Shape{T * ldd});  // (T, D) rows ldd apart
  Tensor q = Tensor::empty(Shape{T * D});                                          // (T, D)
  const int64_t ldqkv = 3 * D + kRowPad;  // rows 3D apart would be 4 KiB multiples (kRowPad)
  Tensor qkv = Tensor::empty(Shape{T * ldqkv});  // (T, 3D): q, k, v side by side, rows ldqkv apart
  Tensor ff = Tensor::empty(Shape{T * ldf});     // (T, F) rows ldf apart
  std::vector<real> gate(static_cast<size_t>(H * T), real(1));               // (H, T)
  const real scale = static_cast<real>(1.0 / std::sqrt(double(d)));
  // Query rows per block of scores: 512 KB of them (half of L2), whole tiles of the kernel.
  const int64_t query_block = std::min<int64_t>(T, std::max<int64_t>(12, (int64_t(128) << 10) / T / 12 * 12));

  // Pre-LN, the residual of each sublayer (its output in q) is added to x in the same pass as
  // the next LayerNorm reads x: `pending` says q holds a residual not yet added.
  bool pending = false;
  for (const Weights::Layer& Lw : w.layers) {
    const real* a_in = x;  // the attention's input: LN(x) pre-LN, x itself post-LN; rows lda apart
    int64_t lda = D;
    if (c.layer_norm_first) {
      if (pending) add_then_layer_norm(x, q.data(), Lw.ln1_w, Lw.ln1_b, h.data(), ldd, T);
      else layer_norm_rows(x, D, Lw.ln1_w, Lw.ln1_b, h.data(), ldd, T);
      pending = false;
      a_in = h.data(), lda = ldd;
    }
    gemm_packed(T, a_in, lda, *Lw.qkv, Lw.bqkv.data(), qkv.data(), ldqkv);
    // Gate G[n, i] = a (b·s_n − 1) + 2 with a, b = σ of the sums of grep_linear's outputs 0–3, 4–7
    // on the head's slice of the attention input.
    // The 8 outputs of every head of frame t are one small product: the frame's H slices of d
    // channels as H rows d apart against the packed (8, d) weight.
    if (Lw.grep) {
      parallel_for(T, H * 8 * d, [&](int64_t t0, int64_t t1) {
        std::vector<real> z(static_cast<size_t>(H * 8));  // (H, 8): grep_linear of each head's slice
        for (int64_t t = t0; t < t1; ++t) {
          gemm_packed(H, a_in + t * lda, d, *Lw.grep, Lw.grep_b.data(), z.data(), 8);
          for (int64_t n = 0; n < H; ++n) {
            const real* zn = z.data() + n * 8;
            const real sa = zn[0] + zn[1] + zn[2] + zn[3], sb = zn[4] + zn[5] + zn[6] + zn[7];
            const real ga = real(1) / (real(1) + std::exp(-sa)), gb = real(1) / (real(1) + std::exp(-sb));
            gate[n * T + t] = ga * (gb * Lw.grep_a[n] - real(1)) + real(2);
          }
        }
      });
    }
    // Per head, on one thread each (heads split over the team): scores = q kᵀ against k packed
    // straight out of qkv's columns, then scale, bias and softmax row by row while the row is in
    // L1, then scores · v against v packed the same way, written into the head's columns of att;
    // in blocks of query rows whose scores stay in L2 (all 219 rows of a DSG window at once).
    // Scaling the scores equals PyTorch's scaling of q first when the scale is a power of two
    // (head_dim 64: 1/8); otherwise they differ by a rounding.
    parallel_for(H, 4 * T * T * d, [&](int64_t n0, int64_t n1) {
      Tensor s_rows = Tensor::empty(Shape{query_block * T});  // (query_block, T keys)
      for (int64_t n = n0; n < n1; ++n) {
        const real* qn = qkv.data() + n * d;  // (T, d) rows ldqkv apart, and likewise k and v
        const PackedMatrix kn(qn + D, T, d, ldqkv, 1, Precision::Float32);      // kᵀ: (keys T, d)
        const PackedMatrix vn(qn + 2 * D, d, T, 1, ldqkv, Precision::Float32);  // vᵀ: (d, keys T)
        for (int64_t i0 = 0; i0 < T; i0 += query_block) {
          const int64_t rows = std::min(query_block, T - i0);
          gemm_packed(rows, qn + i0 * ldqkv, ldqkv, kn, nullptr, s_rows.data(), T);
          for (int64_t r = 0; r < rows; ++r) {
            const int64_t i = i0 + r;
            real* sr = s_rows.data() + r * T;
            if (!rel.empty()) {
              const real g = gate[n * T + i];
              const real* rb = rel.data() + n * (2 * T - 1) + (T - 1) - i;  // rb[j] = bias(j − i)
              for (int64_t j = 0; j < T; ++j) sr[j] = sr[j] * scale + g * rb[j];
            } else {
              for (int64_t j = 0; j < T; ++j) sr[j] *= scale;
            }
            softmax_forward(sr, nullptr, 1, sr, 1, T);
          }
          gemm_packed(rows, s_rows.data(), T, vn, nullptr, att.data() + i0 * ldd + n * d, ldd);
        }
      }
    });
    gemm_packed(T, att.data(), ldd, *Lw.out, Lw.bout.data(), q.data(), D);  // the attention's output
    const real* f_in = x;
    int64_t ldi = D;
    if (c.layer_norm_first) {
      add_then_layer_norm(x, q.data(), Lw.ln2_w, Lw.ln2_b, h.data(), ldd, T);
      f_in = h.data(), ldi = ldd;
    } else {
      add_inplace(x, q.data(), T * D);
      layer_norm(x, Lw.ln1_w, Lw.ln1_b, x, T);
    }
    lap(&WavLMStageTimes::attention);
    // GELU on each output tile while it is in L1 (the zero padding of ff is never written).
    gemm_packed(T, f_in, ldi, *Lw.fc1, Lw.b1.data(), ff.data(), ldf, PackedEpilogue::Gelu);
    gemm_packed(T, ff.data(), ldf, *Lw.fc2, Lw.b2.data(), q.data(), D);
    if (c.layer_norm_first) {
      pending = true;  // added by the next layer's first LayerNorm, or below
    } else {
      add_inplace(x, q.data(), T * D);
      layer_norm(x, Lw.ln2_w, Lw.ln2_b, x, T);
    }
    lap(&WavLMStageTimes::ffn);
  }
  if (pending) add_inplace(x, q.data(), T * D);
  if (c.layer_norm_first) layer_norm(x, w.enc_ln_w, w.enc_ln_b, x, T);
  for (int64_t i = 0; i < T * D; ++i)
    DG_CHECK(std::isfinite(x[i]), "WavLM: the features are not finite (frame ", i / D, "); a damaged model file?");
  return out;
}

DG_NAMESPACE_END
