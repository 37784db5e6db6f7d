#include "diffusion/forward_file.hpp"

#include "diffusion/gaussian.hpp"
#include "nn/checkpoint.hpp"

DG_NAMESPACE_BEGIN

DenoiserInput read_denoiser_input(const H5File& f, const DenoiserConfig& c, Tensor* target) {
  std::vector<std::string> needed = {"x_t", "t", "style", "seed", "audio"};
  if (c.has_text()) needed.push_back("text");
  std::string missing;
  for (const auto& n : needed)
    if (!f.is_dataset("/" + n)) missing += " " + n;
  DG_CHECK(missing.empty(), f.filename(), ": missing input datasets:", missing);
  DenoiserInput in;
  in.x_t = f.read("/x_t");
  Shape ts;
  in.t = f.read_i64("/t", &ts);
  DG_CHECK(ts.ndim() == 1, f.filename(), ":/t must be (B,), got ", ts.str());
  in.style = f.read("/style");
  in.seed = f.read("/seed");
  in.audio = f.read("/audio");
  if (f.is_dataset("/text")) in.text = f.read("/text");
  if (f.is_dataset("/style_keep")) in.style_keep = f.read("/style_keep");
  if (f.is_dataset("/seed_keep")) in.seed_keep = f.read("/seed_keep");
  in.force_mask = f.has_attr("/", "force_mask") && f.attr_int("/", "force_mask") != 0;
  Tensor tg;
  if (f.is_dataset("/target")) tg = f.read("/target");
  try {
    check_denoiser_input(c, in, tg);
  } catch (const Error& e) {
    DG_FAIL(f.filename(), ": ", e.what());
  }
  if (target) *target = tg;
  return in;
}

void write_denoiser_input(H5File& f, const DenoiserInput& in, const Tensor& target) {
  f.write("/x_t", in.x_t);
  f.write_i64("/t", in.t, Shape{static_cast<int64_t>(in.t.size())});
  f.write("/style", in.style);
  f.write("/seed", in.seed);
  f.write("/audio", in.audio);
  if (in.text.defined()) f.write("/text", in.text);
  if (in.style_keep.defined()) f.write("/style_keep", in.style_keep);
  if (in.seed_keep.defined()) f.write("/seed_keep", in.seed_keep);
  if (target.defined()) f.write("/target", target);
  f.set_attr("/", "force_mask", static_cast<int64_t>(in.force_mask ? 1 : 0));
}

void run_forward_file(const std::string& checkpoint, const std::string& input, const std::string& output,
                      bool with_grad) {
  std::unique_ptr<Denoiser> model = load_denoiser(checkpoint);
  model->eval();
  Tensor target;
  DenoiserInput in;
  {
    H5File f(input, H5File::Mode::Read);
    in = read_denoiser_input(f, model->config(), &target);
  }
  DG_CHECK(!with_grad || target.defined(), input, ": --grad needs a target dataset (B, M, D)");
  Generator unused(0);
  Var x0;
  Var loss;
  if (with_grad) {
    x0 = model->forward(in, unused);
    loss = x0_loss(x0, target);
    loss.backward();
  } else {
    // The sampler's path: packed weights and the fused encoder, so the parity tests that
    // compare this output with PyTorch check the inference kernels too.
    model->pack_weights();
    NoGradGuard no_grad;
    x0 = model->forward(in, unused);
  }
  write_h5_atomically(output, [&](H5File& out) {
    out.write("/x0_hat", x0.value());
    if (with_grad) {
      out.write("/loss", loss.value());
      for (auto& [name, p] : model->named_parameters()) {
        Tensor g = p.grad().defined() ? p.grad() : Tensor::zeros(p.shape());
        out.write("/grad/" + name, g);
      }
    }
  });
}

DG_NAMESPACE_END
