#include "gesture_encoder.hpp"

#include <filesystem>

#include "autograd/ops.hpp"
#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"

namespace dg {

constexpr const char* kEncoderFormat = "deepgesture-encoder";

GestureAutoencoder::GestureAutoencoder(const EncoderConfig& c, Generator& init)
    : cfg_(c),
      frame_in_(c.motion_dim, c.frame_dim, init),
      enc1_(c.window * c.frame_dim, c.hidden, init),
      enc2_(c.hidden, c.embed_dim, init),
      dec1_(c.embed_dim, c.hidden, init),
      dec2_(c.hidden, c.window * c.frame_dim, init),
      frame_out_(c.frame_dim, c.motion_dim, init) {
  register_module("frame_in", frame_in_);
  register_module("encoder.0", enc1_);
  register_module("encoder.1", enc2_);
  register_module("decoder.0", dec1_);
  register_module("decoder.1", dec2_);
  register_module("frame_out", frame_out_);
}

Var GestureAutoencoder::encode(const Var& x) const {
  const int64_t B = x.shape()[0];
  const Var f = gelu(frame_in_.forward(x));                                    // (B, W, F)
  const Var h = gelu(enc1_.forward(reshape(f, Shape{B, cfg_.window * cfg_.frame_dim})));  // (B, H)
  return enc2_.forward(h);                                                     // (B, E)
}

Var GestureAutoencoder::decode(const Var& z) const {
  const int64_t B = z.shape()[0];
  const Var h = gelu(dec1_.forward(z));                                     // (B, H)
  const Var f = gelu(reshape(dec2_.forward(h), Shape{B, cfg_.window, cfg_.frame_dim}));  // (B, W, F)
  return frame_out_.forward(f);                                             // (B, W, D)
}

void save_gesture_encoder(const std::string& path, const GestureAutoencoder& m, const NormStats& stats, int64_t step) {
  write_atomically(path, [&](const std::string& tmp) {
    H5File f(tmp, H5File::Mode::Create);
    f.set_attr("/", "format", std::string(kEncoderFormat));
    f.set_attr("/", "version", int64_t{1});
    const EncoderConfig& c = m.config();
    f.set_attr("/", "window", c.window);
    f.set_attr("/", "motion_dim", c.motion_dim);
    f.set_attr("/", "frame_dim", c.frame_dim);
    f.set_attr("/", "hidden", c.hidden);
    f.set_attr("/", "embed_dim", c.embed_dim);
    f.set_attr("/", "step", step);
    for (const auto& [name, p] : m.named_parameters()) f.write("/model/" + name, p.value());
    write_norm_stats(f, "/stats/motion", stats);
  });
}

GestureEncoderFile load_gesture_encoder(const std::string& path) {
  DG_CHECK(std::filesystem::exists(path), path, ": no such encoder file");
  H5File f(path, H5File::Mode::Read);
  DG_CHECK(f.has_attr("/", "format") && f.attr_string("/", "format") == kEncoderFormat, path,
           " is not a gesture encoder (make one with dg-eval train-encoder)");
  EncoderConfig c;
  c.window = f.attr_int("/", "window");
  c.motion_dim = f.attr_int("/", "motion_dim");
  c.frame_dim = f.attr_int("/", "frame_dim");
  c.hidden = f.attr_int("/", "hidden");
  c.embed_dim = f.attr_int("/", "embed_dim");
  GestureEncoderFile e;
  Generator init(0);
  e.model = std::make_unique<GestureAutoencoder>(c, init);
  for (auto& [name, p] : e.model->named_parameters()) {
    const std::string key = "/model/" + name;
    DG_CHECK(f.is_dataset(key), path, ": missing ", key);
    const Tensor t = f.read(key);
    DG_CHECK(t.shape() == p.value().shape(), path, ":", key, " is ", t.shape().str(), ", expected ",
             p.value().shape().str());
    std::copy(t.data(), t.data() + t.numel(), p.value().data());
  }
  e.model->eval();
  e.stats = read_norm_stats(f, "/stats/motion");
  DG_CHECK(e.stats.dim() == c.motion_dim, path, ": statistics of ", e.stats.dim(), " dims for a ", c.motion_dim,
           "-d encoder");
  e.step = f.attr_int("/", "step");
  return e;
}

FeatureMatrix embed_motion(const GestureEncoderFile& e, const FeatureMatrix& raw) {
  const EncoderConfig& c = e.model->config();
  DG_CHECK(raw.cols() == c.motion_dim, "the encoder takes ", c.motion_dim, "-d features, got ", raw.cols(), "-d");
  const int64_t stride = std::max<int64_t>(1, c.window / 2);
  const int64_t n = raw.rows() >= c.window ? (raw.rows() - c.window) / stride + 1 : 0;
  FeatureMatrix out(n, c.embed_dim);
  if (n == 0) return out;
  Tensor x = Tensor::empty(Shape{n, c.window, c.motion_dim}, "windows");  // (n, W, D)
  std::vector<double> row(static_cast<size_t>(c.motion_dim));
  for (int64_t w = 0; w < n; ++w)
    for (int64_t t = 0; t < c.window; ++t) {
      for (int64_t d = 0; d < c.motion_dim; ++d) row[d] = raw(w * stride + t, d);
      e.stats.normalize(row.data(), 1);
      for (int64_t d = 0; d < c.motion_dim; ++d) x[(w * c.window + t) * c.motion_dim + d] = static_cast<real>(row[d]);
    }
  NoGradGuard no_grad;
  const Var z = e.model->encode(Var(x));  // (n, E)
  for (int64_t i = 0; i < n * c.embed_dim; ++i) out.data()[i] = z.value()[i];
  return out;
}

}  // namespace dg
