// dg-eval train-encoder: train the gesture autoencoder (gesture_encoder.hpp) on a dataset's
// training clips, for FGD in a learned space (dg-eval --encoder / sample-and-score --encoder).
//   dg-eval train-encoder --dataset data/synthetic/dataset.h5 -o runs/encoder.h5
#include <chrono>
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>

#include "autograd/ops.hpp"
#include "cli.hpp"
#include "data/dataset_file.hpp"
#include "gesture_encoder.hpp"
#include "nn/adamw.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {
using namespace dg;

struct Clips {
  std::vector<std::vector<real>> motion;  // (clips)(frames·D) normalised
  std::vector<int64_t> frames;
};

Clips read_split(const H5File& f, const DatasetInfo& info, const NormStats& stats, const std::string& split,
                 int64_t window) {
  Clips c;
  const int64_t D = info.header.motion_dim;
  for (const std::string& name : info.clip_names) {
    const std::string g = "/clips/" + name;
    if (f.attr_string(g, "split") != split) continue;
    Shape shape;
    std::vector<double> m = f.read_f64(g + "/motion", &shape);
    if (shape[0] < window) continue;
    stats.normalize(m.data(), shape[0]);
    c.motion.emplace_back(m.begin(), m.end());
    c.frames.push_back(shape[0]);
    DG_CHECK(shape[1] == D, f.filename(), ":", g, "/motion is ", shape[1], "-d, the header says ", D);
  }
  return c;
}

// B random windows (clip uniform by window count, start uniform) -> (B, W, D).
Tensor batch_of(const Clips& c, int64_t B, int64_t W, int64_t D, Generator& gen) {
  int64_t total = 0;
  for (int64_t f : c.frames) total += f - W + 1;
  Tensor x = Tensor::empty(Shape{B, W, D}, "windows");  // (B, W, D)
  for (int64_t b = 0; b < B; ++b) {
    int64_t k = static_cast<int64_t>(gen.next_below(static_cast<uint64_t>(total)));
    size_t clip = 0;
    while (k >= c.frames[clip] - W + 1) k -= c.frames[clip] - W + 1, ++clip;
    std::copy(c.motion[clip].begin() + k * D, c.motion[clip].begin() + (k + W) * D, x.data() + b * W * D);
  }
  return x;
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval train-encoder",
                        "train the gesture autoencoder whose embedding dg-eval's FGD can use (--encoder)");
  opts.add_options()
    ("dataset", "dg-prepare dataset (HDF5); trained on its train clips, validated on its valid clips",
     cxxopts::value<std::string>())
    ("o,output", "the encoder file (HDF5)", cxxopts::value<std::string>())
    ("steps", "training steps", cxxopts::value<int64_t>()->default_value("1000"))
    ("batch", "windows per step", cxxopts::value<int64_t>()->default_value("32"))
    ("lr", "AdamW learning rate", cxxopts::value<double>()->default_value("1e-3"))
    ("checkpoint-every", "also write the file every N steps (0 = only at the end)",
     cxxopts::value<int64_t>()->default_value("500"));
  cli::add_seed_option(opts, "random seed", "1");
  cli::add_threads_option(opts, "", "0");
  const auto args = cli::parse(opts, argc, argv,
                               {"--dataset DATASET.h5 -o ENCODER.h5 [options]",
                                {"dg-eval train-encoder --dataset data/synthetic/dataset.h5 -o runs/encoder.h5",
                                 "dg-eval --real R --generated G --encoder runs/encoder.h5   # adds fgd_encoder"},
                                ""});
  DG_CHECK(args.count("dataset"), "--dataset is required");
  DG_CHECK(args.count("output"), "-o/--output is required");
  const int64_t steps = args["steps"].as<int64_t>(), B = args["batch"].as<int64_t>();
  const int64_t every = args["checkpoint-every"].as<int64_t>();
  DG_CHECK(steps >= 1, "--steps must be >= 1, got ", steps);
  DG_CHECK(B >= 1, "--batch must be >= 1, got ", B);
  DG_CHECK(every >= 0, "--checkpoint-every must be >= 0, got ", every);
  const double lr = args["lr"].as<double>();
  DG_CHECK(lr > 0 && std::isfinite(lr), "--lr must be > 0, got ", lr);
  cli::apply_threads_option(args);
  const std::string dataset = args["dataset"].as<std::string>(), out = args["output"].as<std::string>();

  DG_CHECK(std::filesystem::exists(dataset), dataset, ": no such dataset");
  H5File f(dataset, H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  const NormStats stats = read_norm_stats(f, "/stats/motion");
  EncoderConfig cfg;
  cfg.motion_dim = info.header.motion_dim;
  const Clips train = read_split(f, info, stats, "train", cfg.window);
  const Clips valid = read_split(f, info, stats, "valid", cfg.window);
  DG_CHECK(!train.motion.empty(), dataset, ": no training clip of at least ", cfg.window, " frames");

  Generator gen(args["seed"].as<uint64_t>());
  GestureAutoencoder model(cfg, gen);
  AdamWOptions ao;
  ao.lr = lr;
  ao.weight_decay = 0;
  AdamW optim(model.named_parameters(), ao);
  std::printf("dg-eval train-encoder: %zu train clips, %lld parameters, %lld steps of %lld windows\n",
              train.motion.size(), static_cast<long long>(model.parameter_count()), static_cast<long long>(steps),
              static_cast<long long>(B));
  const auto t0 = std::chrono::steady_clock::now();
  double first = 0, recent = 0;
  for (int64_t step = 1; step <= steps; ++step) {
    const Tensor x = batch_of(train, B, cfg.window, cfg.motion_dim, gen);
    optim.zero_grad();
    Var loss = mse_loss(model.decode(model.encode(Var(x))), x);
    loss.backward();
    optim.step();
    const double l = loss.item();
    if (step == 1) first = l;
    recent = step == 1 ? l : 0.95 * recent + 0.05 * l;
    if (step % 100 == 0 || step == steps)
      std::printf("step %6lld  loss %.5f  (%.1f s)\n", static_cast<long long>(step), recent,
                  seconds_since(t0));
    if ((every > 0 && step % every == 0) || step == steps) save_gesture_encoder(out, model, stats, step);
  }
  model.eval();
  if (!valid.motion.empty()) {
    NoGradGuard no_grad;
    Generator vgen(12345);
    const Tensor x = batch_of(valid, 256, cfg.window, cfg.motion_dim, vgen);
    std::printf("validation loss %.5f (256 held-out windows)\n", mse_loss(model.decode(model.encode(Var(x))), x).item());
  }
  std::printf("loss %.5f -> %.5f; wrote %s\n", first, recent, out.c_str());
  return 0;
}

cli::Register reg("train-encoder", "train the gesture autoencoder for FGD in a learned space", run);
}  // namespace
