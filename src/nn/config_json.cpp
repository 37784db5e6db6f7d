#include "nn/config_json.hpp"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <iomanip>
#include <map>
#include <sstream>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {
// One table of every field, so writing and reading cannot drift apart.
struct Field {
  std::function<std::string(const DenoiserConfig&)> write;
  std::function<void(DenoiserConfig&, const YAML::Node&)> read;
};

template <class T>
Field scalar(T DenoiserConfig::*member) {
  return {[member](const DenoiserConfig& c) {
            std::ostringstream os;
            os << std::setprecision(17) << c.*member;
            return os.str();
          },
          [member](DenoiserConfig& c, const YAML::Node& n) { c.*member = n.as<T>(); }};
}

Field flag(bool DenoiserConfig::*member) {
  return {[member](const DenoiserConfig& c) { return std::string(c.*member ? "true" : "false"); },
          [member](DenoiserConfig& c, const YAML::Node& n) { c.*member = n.as<bool>(); }};
}

const std::vector<std::pair<std::string, Field>>& fields() {
  static const std::vector<std::pair<std::string, Field>> f = {
      {"text_dim", scalar(&DenoiserConfig::text_dim)},
      {"audio_dim", scalar(&DenoiserConfig::audio_dim)},
      {"motion_dim", scalar(&DenoiserConfig::motion_dim)},
      {"n_poses", scalar(&DenoiserConfig::n_poses)},
      {"n_seed", scalar(&DenoiserConfig::n_seed)},
      {"latent_dim", scalar(&DenoiserConfig::latent_dim)},
      {"style_latent", scalar(&DenoiserConfig::style_latent)},
      {"audio_latent", scalar(&DenoiserConfig::audio_latent)},
      {"layers", scalar(&DenoiserConfig::layers)},
      {"heads", scalar(&DenoiserConfig::heads)},
      {"ff_size", scalar(&DenoiserConfig::ff_size)},
      {"local_heads", scalar(&DenoiserConfig::local_heads)},
      {"attention_window", scalar(&DenoiserConfig::attention_window)},
      {"local_residual", flag(&DenoiserConfig::local_residual)},
      {"dropout", scalar(&DenoiserConfig::dropout)},
      {"max_timesteps", scalar(&DenoiserConfig::max_timesteps)},
      {"styles",
       {[](const DenoiserConfig& c) {
          std::string s = "[";
          for (size_t i = 0; i < c.styles.size(); ++i) s += (i ? ", \"" : "\"") + c.styles[i] + "\"";
          return s + "]";
        },
        [](DenoiserConfig& c, const YAML::Node& n) { c.styles = n.as<std::vector<std::string>>(); }}},
  };
  return f;
}
}  // namespace

std::string config_to_json(const DenoiserConfig& c) {
  std::string s = "{";
  bool first = true;
  for (const auto& [key, field] : fields()) {
    s += (first ? "\"" : ", \"") + key + "\": " + field.write(c);
    first = false;
  }
  return s + "}";
}

DenoiserConfig config_from_json(const std::string& json, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(json);
  } catch (const YAML::Exception& e) {
    DG_FAIL(where, ": the model configuration is not valid JSON: ", e.what());
  }
  DG_CHECK(root.IsMap(), where, ": the model configuration must be a JSON object");
  DenoiserConfig c;
  for (const auto& kv : root) {
    // A key must be a string: YAML (which parses the JSON) also allows lists, maps and anchors
    // there, and as<std::string>() would throw its own exception for them.
    DG_CHECK(kv.first.IsScalar(), where, ": the model configuration has a key that is not a string");
    const std::string key = kv.first.Scalar();
    // Checkpoints written before condition dropout became the trainer's alone carry the
    // model's unused copy of its rate; the rate that trained them is in run_config (train.p_*_mask).
    if (key == "cond_mask_prob") continue;
    const Field* field = nullptr;
    for (const auto& [k, f] : fields())
      if (k == key) field = &f;
    DG_CHECK(field, where, ": unknown configuration key '", key, "'");
    try {
      field->read(c, kv.second);
    } catch (const YAML::Exception&) {
      DG_FAIL(where, ": configuration key '", key, "' has the wrong type");
    }
  }
  try {
    c.validate();
  } catch (const Error& e) {
    DG_FAIL(where, ": ", e.what());
  }
  return c;
}

DG_NAMESPACE_END
