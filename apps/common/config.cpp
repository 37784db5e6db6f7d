#include "config.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "smoothing_limits.hpp"
#include "tensor/error.hpp"

namespace dg {

namespace {

// Where a value came from: "configs/a.yaml:12" or "--set train.lr=1".
std::string where(const std::string& source, const YAML::Node& node) {
  if (node.Mark().line >= 0 && source.rfind("--set", 0) != 0) return source + ":" + std::to_string(node.Mark().line + 1);
  return source;
}

std::string scalar_text(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

// The shortest text that reads back as exactly the same double (3e-05, not 3.0000000000000001e-05).
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // Keep it a YAML float, not an integer: 1 -> 1.0.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// One key of a section: how to read it (with its type and range checks) and how to write it.
struct Field {
  std::string key;
  std::function<void(const YAML::Node&, const std::string& what)> read;  // what = "file:line: section.key"
  std::function<void(YAML::Emitter&)> write;
};

template <class T>
T as_scalar(const YAML::Node& node, const std::string& what, const char* type) {
  DG_CHECK(node.IsScalar(), what, ": expected ", type, ", got ", scalar_text(node));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    DG_FAIL(what, ": expected ", type, ", got ", scalar_text(node));
  }
}

Field int_field(const std::string& key, int64_t& ref, int64_t lo, int64_t hi = std::numeric_limits<int64_t>::max()) {
  return {key,
          [&ref, lo, hi](const YAML::Node& n, const std::string& what) {
            const int64_t v = as_scalar<int64_t>(n, what, "an integer");
            DG_CHECK(v >= lo && v <= hi, what, ": ", v, " is out of range [", lo, ", ",
                     hi == std::numeric_limits<int64_t>::max() ? std::string("inf") : std::to_string(hi), "]");
            ref = v;
          },
          [&ref, key](YAML::Emitter& e) { e << YAML::Key << key << YAML::Value << ref; }};
}

// lo_open / hi_open: whether the bound itself is excluded.
Field real_field(const std::string& key, double& ref, double lo, double hi, bool lo_open = false, bool hi_open = false) {
  return {key,
          [&ref, lo, hi, lo_open, hi_open](const YAML::Node& n, const std::string& what) {
            const double v = as_scalar<double>(n, what, "a number");
            const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
            DG_CHECK(ok, what, ": ", v, " is out of range ", lo_open ? "(" : "[", lo, ", ", hi, hi_open ? ")" : "]");
            ref = v;
          },
          [&ref, key](YAML::Emitter& e) { e << YAML::Key << key << YAML::Value << shortest(ref); }};
}

Field bool_field(const std::string& key, bool& ref) {
  return {key, [&ref](const YAML::Node& n, const std::string& what) { ref = as_scalar<bool>(n, what, "true or false"); },
          [&ref, key](YAML::Emitter& e) { e << YAML::Key << key << YAML::Value << ref; }};
}

// choices empty = any string.
Field string_field(const std::string& key, std::string& ref, std::vector<std::string> choices = {}) {
  return {key,
          [&ref, choices](const YAML::Node& n, const std::string& what) {
            const auto v = as_scalar<std::string>(n, what, "a string");
            if (!choices.empty()) {
              bool ok = false;
              std::string list;
              for (const auto& c : choices) {
                ok |= c == v;
                list += (list.empty() ? "" : ", ") + c;
              }
              DG_CHECK(ok, what, ": '", v, "' is not one of ", list);
            }
            ref = v;
          },
          [&ref, key](YAML::Emitter& e) { e << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << ref; }};
}

Field strings_field(const std::string& key, std::vector<std::string>& ref) {
  return {key,
          [&ref](const YAML::Node& n, const std::string& what) {
            DG_CHECK(n.IsSequence(), what, ": expected a list of strings, got ", scalar_text(n));
            std::vector<std::string> v;
            std::set<std::string> seen;
            for (const auto& item : n) {
              const auto s = as_scalar<std::string>(item, what, "a list of strings");
              DG_CHECK(!s.empty(), what, ": empty name in the list");
              DG_CHECK(seen.insert(s).second, what, ": '", s, "' appears twice");
              v.push_back(s);
            }
            DG_CHECK(!v.empty(), what, ": the list is empty");
            ref = std::move(v);
          },
          [&ref, key](YAML::Emitter& e) { e << YAML::Key << key << YAML::Value << YAML::Flow << ref; }};
}

struct Section {
  std::string name;
  std::vector<Field> fields;
};

// The schema, bound to one Config's members.
std::vector<Section> schema(Config& c) {
  DenoiserConfig& m = c.model;
  DiffusionConfig& d = c.diffusion;
  DataConfig& a = c.data;
  TrainConfig& t = c.train;
  SampleConfig& s = c.sample;
  return {
      {"model",
       {int_field("motion_dim", m.motion_dim, 1), int_field("n_poses", m.n_poses, 1), int_field("n_seed", m.n_seed, 1),
        int_field("latent_dim", m.latent_dim, 2), int_field("style_latent", m.style_latent, 1),
        int_field("audio_latent", m.audio_latent, 1), int_field("layers", m.layers, 1), int_field("heads", m.heads, 1),
        int_field("ff_size", m.ff_size, 1), int_field("local_heads", m.local_heads, 1),
        int_field("attention_window", m.attention_window, 1), bool_field("local_residual", m.local_residual),
        real_field("dropout", m.dropout, 0.0, 1.0, false, true),
        int_field("max_timesteps", m.max_timesteps, 1), strings_field("styles", m.styles)}},
      {"diffusion", {int_field("steps", d.steps, 2, 100000), string_field("schedule", d.schedule, {"cosine"})}},
      {"data",
       {string_field("dataset", a.dataset), string_field("audio_feature", a.audio_feature, {"precomputed", "zeggs-logmel81"}),
        int_field("audio_dim", a.audio_dim, 1), bool_field("text", a.text), int_field("text_dim", a.text_dim, 1),
        string_field("load", a.load, {"auto", "memory", "stream"}),
        string_field("audio_normalization", a.audio_normalization, {"none", "zscore"})}},
      {"train",
       {int_field("batch_size", t.batch_size, 1), real_field("lr", t.lr, 0.0, 1.0, true),
        string_field("lr_decay", t.lr_decay, {"constant", "cosine"}), real_field("lr_final", t.lr_final, 0.0, 1.0),
        int_field("warmup_steps", t.warmup_steps, 0), real_field("ema_decay", t.ema_decay, 0.0, 1.0, false, true),
        real_field("weight_decay", t.weight_decay, 0.0, 1.0), real_field("beta1", t.beta1, 0.0, 1.0, false, true),
        real_field("beta2", t.beta2, 0.0, 1.0, false, true), real_field("eps", t.eps, 0.0, 1.0, true),
        int_field("steps", t.steps, 1), real_field("p_style_mask", t.p_style_mask, 0.0, 1.0),
        real_field("p_seed_mask", t.p_seed_mask, 0.0, 1.0),
        real_field("velocity_loss", t.velocity_loss, 0.0, 100.0), int_field("seed", t.seed, 0),
        string_field("precision", t.precision, {"float32", "bf16"}),
        int_field("threads", t.threads, 0, 1024), int_field("log_every", t.log_every, 1),
        int_field("val_every", t.val_every, 0), int_field("val_batches", t.val_batches, 1),
        int_field("checkpoint_every", t.checkpoint_every, 1), int_field("keep_last", t.keep_last, 1),
        string_field("output_dir", t.output_dir)}},
      {"sample",
       {int_field("steps", s.steps, 0), real_field("eta", s.eta, 0.0, 10.0),
        real_field("guidance", s.guidance, -100.0, 100.0),
        string_field("guide_against", s.guide_against, {"style+seed", "style", "silence"}),
        int_field("smooth_window", s.smooth_window, 0, kMaxSmoothWindow),
        int_field("smooth_order", s.smooth_order, 0, kMaxSmoothWindow - 1)}},
  };
}

std::string known_keys(const std::vector<Field>& fields) {
  std::string s;
  for (const auto& f : fields) s += (s.empty() ? "" : ", ") + f.key;
  return s;
}

// Relations between keys that no single field can check.
void validate(Config& c) {
  const std::string& src = c.source;
  const DenoiserConfig& m = c.model;
  const SampleConfig& s = c.sample;
  DG_CHECK(s.guide_against != "silence" || s.guidance == 1.0 || c.data.audio_feature == "zeggs-logmel81", src,
           ": sample.guide_against: silence finds the pauses by the built-in feature's energy, but data.audio_feature is '",
           c.data.audio_feature, "' (set sample.guidance: 1 or another sample.guide_against)");
  DG_CHECK(s.steps <= c.diffusion.steps, src, ": sample.steps (", s.steps, ") exceeds diffusion.steps (",
           c.diffusion.steps, "), the steps the model is trained for");
  DG_CHECK(s.smooth_window == 0 || valid_smooth_window(s.smooth_window), src,
           ": sample.smooth_window must be 0 (no smoothing) or an odd number of frames >= 3, got ", s.smooth_window);
  DG_CHECK(s.smooth_window == 0 || valid_smooth_order(s.smooth_order, s.smooth_window), src, ": sample.smooth_order (",
           s.smooth_order, ") must be less than sample.smooth_window (", s.smooth_window, ")");
  DG_CHECK(c.train.lr_final <= c.train.lr, src, ": train.lr_final (", c.train.lr_final, ") must not exceed train.lr (",
           c.train.lr, ")");
  DG_CHECK(c.train.warmup_steps <= c.train.steps, src, ": train.warmup_steps (", c.train.warmup_steps,
           ") must not exceed train.steps (", c.train.steps, ")");
  DG_CHECK(c.diffusion.steps <= m.max_timesteps, src, ": diffusion.steps (", c.diffusion.steps,
           ") exceeds model.max_timesteps (", m.max_timesteps, "), the rows of the timestep table");
  // The model's input widths follow the data.
  c.model.audio_dim = c.data.audio_dim;
  c.model.text_dim = c.data.text ? c.data.text_dim : 0;
  try {
    c.model.validate("model.");  // the model's own rules, one place (nn/denoiser_config)
  } catch (const Error& e) {
    DG_FAIL(src, ": ", e.what());
  }
}

void read_field(Config& c, const std::string& section, const std::string& key, const YAML::Node& value,
                const std::string& at) {
  for (auto& s : schema(c)) {
    if (s.name != section) continue;
    for (auto& f : s.fields)
      if (f.key == key) {
        DG_CHECK(value && !value.IsNull(), at, ": ", section, ".", key, " has no value");
        f.read(value, at + ": " + section + "." + key);
        return;
      }
    DG_FAIL(at, ": unknown key '", section, ".", key, "' (", section, " has: ", known_keys(s.fields), ")");
  }
  DG_FAIL(at, ": unknown section '", section, "' (sections: model, diffusion, data, train, sample)");
}

// A section or key name: YAML allows any node as a key ("? [a, b]: 1"), the schema only names.
std::string key_name(const std::string& source, const YAML::Node& key, const char* what) {
  DG_CHECK(key.IsScalar(), where(source, key), ": expected a ", what, " name, got ", scalar_text(key));
  return key.Scalar();
}

void read_document(Config& c, const YAML::Node& root) {
  if (!root || root.IsNull()) return;  // an empty file: all defaults
  DG_CHECK(root.IsMap(), where(c.source, root), ": the configuration must be a mapping of sections");
  for (const auto& sec : root) {
    const std::string section = key_name(c.source, sec.first, "section");
    const YAML::Node& body = sec.second;
    // Unknown sections are reported even when empty.
    bool known = false;
    for (const auto& s : schema(c)) known |= s.name == section;
    DG_CHECK(known, where(c.source, sec.first), ": unknown section '", section, "' (sections: model, diffusion, data, train, sample)");
    if (body.IsNull()) continue;
    DG_CHECK(body.IsMap(), where(c.source, sec.first), ": section '", section, "' must be a mapping of keys");
    for (const auto& kv : body)
      read_field(c, section, key_name(c.source, kv.first, "key"), kv.second, where(c.source, kv.first));
  }
}

}  // namespace

DenoiserConfig Config::denoiser() const { return model; }

namespace {
// One override read into `c`, unchecked against the other keys (validate() does that).
void read_override(Config& c, const std::string& assignment) {
  const std::string at = "--set " + assignment;
  const auto eq = assignment.find('=');
  DG_CHECK(eq != std::string::npos, at, ": expected section.key=value");
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  const auto dot = path.find('.');
  DG_CHECK(dot != std::string::npos && dot > 0 && dot + 1 < path.size(), at, ": expected section.key=value");
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    DG_FAIL(at, ": the value is not valid YAML: ", e.msg);
  }
  if (!value || value.IsNull()) value = YAML::Node(text);  // "" and "~" stay strings
  read_field(c, path.substr(0, dot), path.substr(dot + 1), value, at);
}
}  // namespace

void apply_override(Config& c, const std::string& assignment) {
  read_override(c, assignment);
  validate(c);
}

Config parse_config(const std::string& yaml_text, const std::string& source, const std::vector<std::string>& overrides) {
  Config c;
  c.source = source;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    DG_FAIL(source, ":", e.mark.line + 1, ": YAML syntax error: ", e.msg);
  }
  // The schema checks every node before converting it; should yaml-cpp still throw (a node
  // kind nobody thought of), the user sees where rather than an unnamed library exception.
  try {
    read_document(c, root);
  } catch (const YAML::Exception& e) {
    DG_FAIL(source, e.mark.is_null() ? std::string() : ":" + std::to_string(e.mark.line + 1), ": ", e.msg);
  }
  validate(c);
  // The relations between keys hold after all overrides: "--set a=.. --set b=.." may change
  // two related keys one after the other.
  for (const auto& o : overrides) read_override(c, o);
  if (!overrides.empty()) validate(c);
  return c;
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  DG_CHECK(!std::filesystem::is_directory(path, ec), path, " is a folder; give the YAML configuration file "
           "(e.g. configs/quickstart.yaml)");
  DG_CHECK(std::filesystem::exists(path, ec), path, ": no such configuration file (the configurations of the "
           "repository are in configs/)");
  std::ifstream in(path);
  DG_CHECK(in, path, ": cannot read the configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path, overrides);
}

std::string to_yaml(const Config& config) {
  Config copy = config;  // the schema binds to non-const members
  YAML::Emitter e;
  e << YAML::BeginMap;
  for (auto& s : schema(copy)) {
    e << YAML::Key << s.name << YAML::Value << YAML::BeginMap;
    for (auto& f : s.fields) f.write(e);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace dg
