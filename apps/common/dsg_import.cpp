#include "dsg_import.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <set>

#include "data/bvh.hpp"
#include "data/motion_features.hpp"
#include "data/norm_stats.hpp"
#include "data/skeleton.hpp"
#include "nn/checkpoint.hpp"
#include "nn/denoiser.hpp"
#include "nn/timestep.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/name_mismatch.hpp"
#include "tensor/sha256.hpp"
#include "tensor/torch_file.hpp"

namespace dg {

namespace {

// OHGesture's module prefixes -> ours (SPEC names; everything else is shared).
const std::pair<const char*, const char*> kDeepGesturePrefixes[] = {
    {"speech_linear_encoder.", "WavEncoder."},
    {"style_linear_encoder.", "embed_style."},
    {"seed_gesture_linear.", "embed_text."},
};

std::string our_name(const std::string& name, TorchModelNaming naming) {
  if (naming == TorchModelNaming::DeepGesture)
    for (const auto& [theirs, ours] : kDeepGesturePrefixes)
      if (name.rfind(theirs, 0) == 0) return ours + name.substr(std::string(theirs).size());
  return name;
}

std::string shape_text(const std::vector<int64_t>& s) { return Shape(s).str(); }

// The sizes the weights imply; names absent here fall back to DSG's defaults and are then
// reported by the name check.
DenoiserConfig infer_config(const std::map<std::string, TorchTensorRef>& t) {
  DenoiserConfig c;
  auto dims = [&](const std::string& name, size_t rank) -> const std::vector<int64_t>* {
    auto it = t.find(name);
    return it != t.end() && it->second.sizes.size() == rank ? &it->second.sizes : nullptr;
  };
  if (auto d = dims("input_process.poseEmbedding.weight", 2)) c.latent_dim = (*d)[0], c.motion_dim = (*d)[1];
  if (auto d = dims("WavEncoder.audio_feature_map.weight", 2)) c.audio_latent = (*d)[0], c.audio_dim = (*d)[1];
  c.text_dim = 0;
  if (auto d = dims("text_linear_encoder.text_feature_map.weight", 2)) c.text_dim = (*d)[1];
  if (auto d = dims("embed_style.weight", 2)) {
    c.style_latent = (*d)[0];
    DG_CHECK((*d)[1] == c.style_dim(), "embed_style.weight is ", shape_text(*d), ": the model takes ", (*d)[1],
             " emotions, but DSG's are the ", c.style_dim(), " of ZeroEGGS (Happy, Sad, Neutral, Old, Angry, Relaxed)");
  }
  if (auto d = dims("embed_text.weight", 2); d && c.motion_dim > 0 && (*d)[1] % c.motion_dim == 0)
    c.n_seed = (*d)[1] / c.motion_dim;
  int64_t layers = 0;
  const std::regex layer_re(R"(seqTransEncoder\.layers\.(\d+)\..*)");
  for (const auto& [name, ref] : t) {
    std::smatch m;
    if (std::regex_match(name, m, layer_re)) layers = std::max<int64_t>(layers, std::stoll(m[1]) + 1);
  }
  if (layers > 0) c.layers = layers;
  if (auto d = dims("seqTransEncoder.layers.0.linear1.weight", 2)) c.ff_size = (*d)[0];
  if (auto d = dims("sequence_pos_encoder.pe", 3)) c.max_timesteps = (*d)[0];
  // rel_pos is the rotary of one local head: head_dim / 2 frequencies.
  if (auto d = dims("rel_pos.inv_freq", 1); d && (*d)[0] > 0 && c.latent_dim % (2 * (*d)[0]) == 0)
    c.local_heads = c.latent_dim / (2 * (*d)[0]);
  return c;
}

// The buffers DSG's state_dict holds, with the values our model computes for them.
std::map<std::string, Tensor> expected_buffers(const DenoiserConfig& c) {
  const Tensor table = sinusoidal_table(c.max_timesteps, c.latent_dim);  // (rows, C)
  const Tensor pe = table.reshape(Shape{c.max_timesteps, 1, c.latent_dim});
  const int64_t hd = c.latent_dim / c.local_heads;
  Tensor inv_freq = Tensor::empty(Shape{hd / 2});
  for (int64_t k = 0; k < hd / 2; ++k) inv_freq[k] = static_cast<real>(std::pow(10000.0, -2.0 * double(k) / double(hd)));
  return {{"sequence_pos_encoder.pe", pe}, {"embed_timestep.sequence_pos_encoder.pe", pe}, {"rel_pos.inv_freq", inv_freq}};
}

}  // namespace

DsgImportResult import_torch_denoiser(const DsgImportOptions& o) {
  const TorchFile file(o.checkpoint);
  const PyValue* dict = &file.root();
  DG_CHECK(dict->kind == PyValue::Kind::Dict, o.checkpoint, ": holds a ", dict->describe(),
           ", not a state_dict (DSG saves the model's state_dict itself)");
  // The renamed state_dict; clip_model.* (MDM's text encoder, deleted by DSG's saver) is ignored.
  std::map<std::string, TorchTensorRef> tensors;
  std::vector<std::string> order;
  for (auto& [name, ref] : torch_tensor_dict(*dict, o.checkpoint)) {
    if (name.rfind("clip_model.", 0) == 0) continue;
    const std::string ours = our_name(name, o.naming);
    tensors[ours] = ref;
    order.push_back(ours);
  }

  DsgImportResult result;
  result.config = infer_config(tensors);
  result.config.validate();
  Generator init(0);
  Denoiser model(result.config, init);

  // Every name and shape, all mismatches at once.
  NameMismatches bad;
  std::vector<std::string>& missing = bad.missing;
  std::vector<std::string>& unexpected = bad.unexpected;
  std::vector<std::string>& misshaped = bad.misshaped;
  std::vector<std::string>& wrong_values = bad.wrong_values;
  std::set<std::string> known;
  const auto params = model.named_parameters();
  for (const auto& [name, p] : params) {
    known.insert(name);
    auto it = tensors.find(name);
    if (it == tensors.end()) missing.push_back(name + " " + p.value().shape().str());
    else if (Shape(it->second.sizes) != p.value().shape())
      misshaped.push_back(name + " (file " + shape_text(it->second.sizes) + ", model " + p.value().shape().str() + ")");
  }
  const auto buffers = expected_buffers(result.config);
  for (const auto& [name, want] : buffers) {
    known.insert(name);
    auto it = tensors.find(name);
    if (it == tensors.end()) missing.push_back(name + " " + want.shape().str() + " (buffer)");
    else if (Shape(it->second.sizes) != want.shape())
      misshaped.push_back(name + " (file " + shape_text(it->second.sizes) + ", model " + want.shape().str() + ")");
  }
  for (const std::string& name : order)
    if (!known.count(name)) unexpected.push_back(name + " " + shape_text(tensors[name].sizes));
  if (missing.empty() && misshaped.empty()) {
    // The tables are computed in float32 by PyTorch (sin of angles up to 5000 rad): 1e-3.
    for (const auto& [name, want] : buffers) {
      const Tensor got = file.read(tensors[name], name);
      double worst = 0;
      for (int64_t i = 0; i < got.numel(); ++i) worst = std::max(worst, std::abs(double(got[i]) - double(want[i])));
      if (!(worst <= 1e-3)) wrong_values.push_back(name + " (max |file - formula| = " + std::to_string(worst) + ")");
    }
  }
  if (!bad.empty()) {
    std::string msg = bad.report(
        o.checkpoint + ": the state_dict does not fit a " +
        (o.naming == TorchModelNaming::Dsg ? "DSG" : "DeepGesture (OHGesture)") +
        " denoiser of the sizes its weights imply (motion " + std::to_string(result.config.motion_dim) + ", speech " +
        std::to_string(result.config.audio_dim) + ", text " + std::to_string(result.config.text_dim) + ", " +
        std::to_string(result.config.layers) + " layers; wrong values = buffers differing from the formulas):");
    if (o.naming == TorchModelNaming::Dsg && tensors.count("speech_linear_encoder.audio_feature_map.weight"))
      msg += "\n  (these are OHGesture's names: use `dg-import deepgesture`)";
    if (o.naming == TorchModelNaming::DeepGesture && tensors.count("WavEncoder.audio_feature_map.weight"))
      msg += "\n  (these are DSG's names: use `dg-import dsg`)";
    DG_FAIL(msg);
  }

  for (const auto& [name, p] : params) {
    Tensor dst = p.value();
    const Tensor v = file.read(tensors[name], name);
    for (int64_t i = 0; i < v.numel(); ++i)
      DG_CHECK(std::isfinite(v[i]), o.checkpoint, ": ", name, " holds a non-finite value at element ", i);
    dst.copy_from(v);
    ++result.tensors;
    result.parameters += v.numel();
  }
  result.buffers = static_cast<int64_t>(buffers.size());

  const NormStats stats = load_norm_stats(o.stats);
  DG_CHECK(stats.dim() == result.config.motion_dim, "--stats ", stats.source, ": the statistics have ", stats.dim(),
           " dimensions but the model's motion has ", result.config.motion_dim);
  Skeleton skeleton = read_bvh(o.skeleton).skeleton();
  skeleton.validate();
  const MotionLayout layout = MotionLayout::for_dim(result.config.motion_dim);
  DG_CHECK(layout.joints == skeleton.joints(), o.skeleton, ": the skeleton has ", skeleton.joints(),
           " joints but the model's motion features are for ", layout.joints);
  const std::string sha = file_sha256(o.checkpoint);

  save_checkpoint(o.output, model, nullptr, nullptr, [&](H5File& f) {
    write_norm_stats(f, "/stats/motion", stats);
    write_skeleton(f, "/skeleton", skeleton);
    f.set_attr("/", "audio_feature", std::string(result.config.audio_dim == 81 ? "zeggs-logmel81" : "wavlm"));
    // DSG trains on each window's own WavLM features; dg-sample --wavlm computes them so.
    if (result.config.audio_dim != 81) f.set_attr("/", "wavlm_mode", std::string("dsg-windows"));
    f.set_attr("/", "imported_from", o.checkpoint);
    f.set_attr("/", "imported_sha256", sha);
  });
  return result;
}

}  // namespace dg
