#include "diffusion/train_checkpoint.hpp"

DG_NAMESPACE_BEGIN

NoiseSchedule DiffusionSpec::make() const {
  DG_CHECK(schedule == "cosine", "unknown diffusion schedule '", schedule, "' (known: cosine)");
  return cosine_schedule(steps);
}

void write_diffusion_spec(H5File& f, const DiffusionSpec& spec) {
  if (!f.exists("/diffusion")) f.create_group("/diffusion");
  f.set_attr("/diffusion", "schedule", spec.schedule);
  f.set_attr("/diffusion", "steps", spec.steps);
}

DiffusionSpec read_diffusion_spec(const H5File& f) {
  DiffusionSpec spec;
  if (!f.exists("/diffusion")) return spec;
  spec.schedule = f.attr_string("/diffusion", "schedule");
  spec.steps = f.attr_int("/diffusion", "steps");
  DG_CHECK(spec.steps >= 2, f.filename(), ":/diffusion: steps must be >= 2, got ", spec.steps);
  DG_CHECK(spec.schedule == "cosine", f.filename(), ":/diffusion: unknown schedule '", spec.schedule,
           "' (known: cosine)");
  return spec;
}

void save_training_checkpoint(const std::string& path, const Denoiser& model, const AdamW& optim, const Generator& rng,
                              const DiffusionSpec& diffusion, const DataOrderState& order,
                              const std::function<void(H5File&)>& extra) {
  save_checkpoint(path, model, &optim, &rng, [&](H5File& f) {
    write_diffusion_spec(f, diffusion);
    if (!f.exists("/train")) f.create_group("/train");
    f.set_attr("/train", "step", optim.step_count());
    f.set_attr("/train", "n_windows", order.n_windows);
    f.set_attr("/train", "batch_size", order.batch_size);
    f.set_attr("/train", "data_seed", static_cast<int64_t>(order.seed));
    f.write_i64("/train/data_order", {order.epoch, order.cursor}, Shape{2});
    if (extra) extra(f);
  });
}

DataOrderState load_training_checkpoint(const H5File& f, Denoiser& model, AdamW& optim, Generator& rng,
                                        const DiffusionSpec& diffusion, const DataOrderState& expected) {
  const std::string& name = f.filename();
  DG_CHECK(has_optimizer_state(f) && has_rng_state(f) && f.is_dataset("/train/data_order"), name,
           ": not a training checkpoint (no optimizer, generator or data-order state); it cannot be resumed");
  const DiffusionSpec stored = read_diffusion_spec(f);
  DG_CHECK(stored == diffusion, name, ": the checkpoint was trained for a ", stored.steps, "-step ", stored.schedule,
           " diffusion, this run has diffusion.steps = ", diffusion.steps, " and diffusion.schedule = ",
           diffusion.schedule, "; resuming would not continue the same run");
  load_model_weights(f, model);
  load_optimizer_state(f, optim);
  load_rng_state(f, rng);
  DataOrderState s = expected;
  const auto check = [&](const char* attr, int64_t want) {
    const int64_t got = f.attr_int("/train", attr);
    DG_CHECK(got == want, name, ": the checkpoint was trained with ", attr, " = ", got, ", this run has ", want,
             "; resuming would not continue the same run");
  };
  check("n_windows", expected.n_windows);
  check("batch_size", expected.batch_size);
  check("data_seed", static_cast<int64_t>(expected.seed));
  Shape shape;
  const std::vector<int64_t> v = f.read_i64("/train/data_order", &shape);
  DG_CHECK(v.size() == 2, name, ":/train/data_order must hold 2 values, got ", shape.str());
  s.epoch = v[0];
  s.cursor = v[1];
  return s;
}

DG_NAMESPACE_END
