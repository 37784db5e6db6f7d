#include "nn/checkpoint.hpp"

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "nn/config_json.hpp"
#include "tensor/atomic_file.hpp"
#include "tensor/name_mismatch.hpp"

DG_NAMESPACE_BEGIN

void read_named_tensors(const H5File& f, const std::string& group, const std::vector<std::pair<std::string, Tensor>>& targets,
                        const std::string& what) {
  std::set<std::string> stored;
  if (f.exists(group))
    for (const std::string& full : f.datasets_below(group)) stored.insert(full.substr(group.size() + 1));
  NameMismatches bad;
  std::set<std::string> wanted;
  for (const auto& [name, t] : targets) {
    wanted.insert(name);
    const std::string path = group + "/" + name;
    if (!stored.count(name)) bad.missing.push_back(name);
    else if (f.shape_of(path) != t.shape())
      bad.misshaped.push_back(name + " (file " + f.shape_of(path).str() + ", model " + t.shape().str() + ")");
  }
  for (const std::string& s : stored)
    if (!wanted.count(s)) bad.unexpected.push_back(s);
  DG_CHECK(bad.empty(), bad.report(f.filename() + ": " + what + " in " + group + " do not fit the model:"));
  for (const auto& [name, t] : targets) {
    Tensor v = f.read(group + "/" + name);
    for (int64_t i = 0; i < v.numel(); ++i)
      DG_CHECK(std::isfinite(static_cast<double>(v[i])), f.filename(), ":", group, "/", name, " holds ", v[i],
               " at index ", i, ": the checkpoint is corrupt (or training diverged before it was saved)");
    Tensor dst = t;
    dst.copy_from(v);
  }
}

std::vector<std::pair<std::string, Tensor>> model_tensors(const Denoiser& model) {
  std::vector<std::pair<std::string, Tensor>> out;
  for (auto& [name, p] : model.named_parameters()) out.emplace_back(name, p.value());
  return out;
}

void save_checkpoint(const std::string& path, const Denoiser& model, const AdamW* optim, const Generator* rng,
                     const std::function<void(H5File&)>& extra) {
  write_h5_atomically(path, [&](H5File& f) {
    f.set_attr("/", "format", std::string(kCheckpointFormat));
    f.set_attr("/", "version", kCheckpointVersion);
    f.set_attr("/", "config", config_to_json(model.config()));
    f.create_group("/model");
    for (auto& [name, p] : model.named_parameters()) f.write("/model/" + name, p.value());
    if (optim) {
      f.create_group("/optim");
      f.set_attr("/optim", "step", optim->step_count());
      const AdamWOptions& o = optim->options();
      f.set_attr("/optim", "lr", o.lr);
      f.set_attr("/optim", "beta1", o.beta1);
      f.set_attr("/optim", "beta2", o.beta2);
      f.set_attr("/optim", "eps", o.eps);
      f.set_attr("/optim", "weight_decay", o.weight_decay);
      for (const auto& s : optim->slots()) {
        f.write("/optim/exp_avg/" + s.name, s.exp_avg);
        f.write("/optim/exp_avg_sq/" + s.name, s.exp_avg_sq);
      }
    }
    if (rng) {
      const uint64_t st[2] = {rng->seed(), rng->offset()};
      std::vector<int64_t> v(2);
      std::memcpy(v.data(), st, sizeof st);
      f.write_i64("/train/rng", v, Shape{2});
    }
    if (extra) extra(f);
  });
}

void load_model_weights(const H5File& f, Denoiser& model) {
  const DenoiserConfig stored = read_checkpoint_config(f);
  const std::string a = config_to_json(stored), b = config_to_json(model.config());
  DG_CHECK(a == b, f.filename(), ": the checkpoint's configuration\n  ", a, "\ndoes not match the model's\n  ", b);
  read_named_tensors(f, "/model", model_tensors(model), "parameters");
}

std::unique_ptr<Denoiser> load_denoiser(const std::string& path) {
  H5File f(path, H5File::Mode::Read);
  Generator init(0);
  auto model = std::make_unique<Denoiser>(read_checkpoint_config(f), init);
  load_model_weights(f, *model);
  return model;
}

bool has_optimizer_state(const H5File& f) { return f.exists("/optim"); }

void load_optimizer_state(const H5File& f, AdamW& optim) {
  DG_CHECK(has_optimizer_state(f), f.filename(), ": checkpoint has no optimizer state (/optim)");
  std::vector<std::pair<std::string, Tensor>> m, v;
  for (auto& s : optim.slots()) {
    m.emplace_back(s.name, s.exp_avg);
    v.emplace_back(s.name, s.exp_avg_sq);
  }
  read_named_tensors(f, "/optim/exp_avg", m, "AdamW first moments");
  read_named_tensors(f, "/optim/exp_avg_sq", v, "AdamW second moments");
  optim.set_step_count(f.attr_int("/optim", "step"));
  AdamWOptions& o = optim.options();
  o.lr = f.attr_double("/optim", "lr");
  o.beta1 = f.attr_double("/optim", "beta1");
  o.beta2 = f.attr_double("/optim", "beta2");
  o.eps = f.attr_double("/optim", "eps");
  o.weight_decay = f.attr_double("/optim", "weight_decay");
}

bool has_rng_state(const H5File& f) { return f.is_dataset("/train/rng"); }

void load_rng_state(const H5File& f, Generator& rng) {
  Shape s;
  const std::vector<int64_t> v = f.read_i64("/train/rng", &s);
  DG_CHECK(v.size() == 2, f.filename(), ":/train/rng must hold 2 values, got ", s.str());
  uint64_t st[2];
  std::memcpy(st, v.data(), sizeof st);
  rng.set_state(st[0], st[1]);
}

DG_NAMESPACE_END
