// dg-train [--config FILE] [--set section.key=value ...] [--resume[=CKPT]] [--threads N]
//
// The training run: reads the dataset's train and valid splits, then loops over shuffled
// drop-last batches (trainer.hpp does the step), with a progress display, a JSONL log
// (train.output_dir/train_log.jsonl), validation every train.val_every steps, checkpoints
// every train.checkpoint_every steps and on SIGINT/SIGTERM (keeping the last train.keep_last),
// and an exact --resume.
#include <cxxopts.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "config.hpp"
#include "diffusion/checkpoint_files.hpp"
#include "diffusion/train_checkpoint.hpp"
#include "diffusion/trainer.hpp"
#include "jsonl.hpp"
#include "progress.hpp"
#include "stop_signal.hpp"
#include "tensor/threads.hpp"
#include "window_dataset.hpp"

namespace dg {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// `--set k=v` is taken out of argv before cxxopts sees it: cxxopts would split list values
// such as model.styles=[A,B] at the comma.
std::vector<std::string> take_overrides(int& argc, char** argv) {
  std::vector<std::string> sets;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set") {
      DG_CHECK(i + 1 < argc, "--set needs section.key=value");
      sets.push_back(argv[++i]);
    } else if (a.rfind("--set=", 0) == 0) {
      sets.push_back(a.substr(6));
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return sets;
}

// The sampler needs these to turn outputs back into motion; they travel in every checkpoint.
void write_run_metadata(H5File& ck, const Config& config, const std::string& dataset_path) {
  ck.set_attr("/", "run_config", to_yaml(config));
  ck.set_attr("/", "audio_feature", config.data.audio_feature);
  ck.set_attr("/", "audio_normalization", config.data.audio_normalization);
  H5File data(dataset_path, H5File::Mode::Read);
  for (const char* group : {"/stats", "/skeleton"})
    if (data.exists(group)) ck.copy_from(data, group, group);
  // How the dataset's features were made (speech gain, feature kind, fps), for the sampler.
  if (data.has_attr("/", "config")) ck.set_attr("/", "dataset_config", data.attr_string("/", "config"));
  if (data.has_attr("/", "fps")) ck.set_attr("/", "fps", data.attr_double("/", "fps"));
}

double validation_loss(Trainer& trainer, const WindowDataset& valid, const TrainConfig& t) {
  // The same windows and the same (t, ε) every time, so values are comparable across steps.
  Generator gen(derive_seed(static_cast<uint64_t>(t.seed), SeedStream::Validation));
  const int64_t B = std::min<int64_t>(t.batch_size, valid.size());
  const int64_t batches = std::min<int64_t>(t.val_batches, valid.size() / B);
  double sum = 0;
  for (int64_t k = 0; k < batches; ++k) {
    std::vector<int64_t> ids(static_cast<size_t>(B));
    for (int64_t i = 0; i < B; ++i) ids[static_cast<size_t>(i)] = k * B + i;
    sum += trainer.evaluate(valid.batch(ids), gen);
  }
  return sum / static_cast<double>(batches);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

int run(int argc, char** argv) {
  std::cout << std::unitbuf;  // progress goes to stderr: keep both streams in order in a log
  const std::vector<std::string> overrides = take_overrides(argc, argv);
  cxxopts::Options opts("dg-train", "train the gesture diffusion model (SPEC §2-§3)");
  opts.add_options()("c,config", "YAML run configuration (e.g. configs/quickstart.yaml)", cxxopts::value<std::string>())(
      "set", "override one key, e.g. --set train.batch_size=16 (repeatable)")(
      "resume", "continue exactly from the newest checkpoint in train.output_dir, or --resume=CKPT",
      cxxopts::value<std::string>()->implicit_value(""))(
      "threads", "worker threads (overrides train.threads; 0 = all cores)", cxxopts::value<int>())(
      "print-config", "print the effective configuration and exit")("h,help", "this help");
  auto args = opts.parse(argc, argv);
  if (args.count("help")) {
    std::cout << opts.help() << "\n";
    return 0;
  }
  DG_CHECK(args.count("config"), "missing --config FILE (see --help)");
  std::vector<std::string> all_overrides = overrides;
  if (args.count("threads")) all_overrides.push_back("train.threads=" + std::to_string(args["threads"].as<int>()));
  const Config config = load_config(args["config"].as<std::string>(), all_overrides);
  const TrainConfig& tc = config.train;
  std::cout << "# effective configuration (" << config.source << ")\n" << to_yaml(config) << std::flush;
  if (args.count("print-config")) return 0;
  if (tc.threads > 0) set_num_threads(static_cast<int>(tc.threads));

  // ---- data ----
  DG_CHECK(!config.data.dataset.empty(), config.source, ": data.dataset is not set");
  const DenoiserConfig mc = config.denoiser();
  const DatasetHeader info = WindowDataset::read_header(config.data.dataset);
  DG_CHECK(info.motion_dim == mc.motion_dim, config.data.dataset, ": motion features are ", info.motion_dim,
           "-d but model.motion_dim is ", mc.motion_dim, " (", config.source, ")");
  DG_CHECK(info.audio_dim == mc.audio_dim, config.data.dataset, ": speech features are ", info.audio_dim,
           "-d but data.audio_dim is ", mc.audio_dim, " (", config.source, ")");
  DG_CHECK(!mc.has_text() || info.text_dim == mc.text_dim, config.data.dataset, ": text features are ", info.text_dim,
           "-d but data.text_dim is ", mc.text_dim, " (", config.source, ")");
  DG_CHECK(info.windows.window >= mc.n_poses, config.data.dataset, ": windows of ", info.windows.window,
           " frames are shorter than model.n_poses = ", mc.n_poses);
  DG_CHECK(info.audio_feature == config.data.audio_feature, config.data.dataset, ": speech feature '",
           info.audio_feature, "' but data.audio_feature is '", config.data.audio_feature, "' (", config.source, ")");
  const auto t_load = Clock::now();
  const DataLoading loading = parse_data_loading(config.data.load);
  const AudioNormalization audio_norm = parse_audio_normalization(config.data.audio_normalization);
  const WindowDataset train_set(config.data.dataset, "train", mc.styles, mc.n_poses, mc.has_text(), loading, audio_norm);
  std::unique_ptr<WindowDataset> valid_set;
  if (tc.val_every > 0)
    valid_set = std::make_unique<WindowDataset>(config.data.dataset, "valid", mc.styles, mc.n_poses, mc.has_text(),
                                                loading, audio_norm);
  std::cout << "dataset " << config.data.dataset << ": " << train_set.size() << " train windows"
            << (valid_set ? ", " + std::to_string(valid_set->size()) + " valid" : std::string())
            << (train_set.streaming() ? " (streamed per batch, " : " (in memory, ") << train_set.clip_bytes() / 1048576
            << " MiB of clips; opened in " << fixed(seconds_since(t_load), 1) << " s)\n";
  DG_CHECK(!valid_set || valid_set->size() > 0, config.data.dataset, ": the valid split is empty (set train.val_every: 0)");

  // ---- model, optimizer, generators, data order ----
  const uint64_t seed = static_cast<uint64_t>(tc.seed);
  Generator init(derive_seed(seed, SeedStream::Init)), rng(derive_seed(seed, SeedStream::Train));
  Denoiser model(mc, init);
  AdamW optim(model.named_parameters(), AdamWOptions{tc.lr, tc.beta1, tc.beta2, tc.eps, tc.weight_decay});
  const uint64_t order_seed = derive_seed(seed, SeedStream::DataOrder);
  WindowSampler sampler(train_set.size(), tc.batch_size, order_seed);
  Trainer trainer(model, optim, rng, cosine_schedule(config.diffusion.steps),
                  TrainerOptions{tc.p_style_mask, tc.p_seed_mask});
  std::cout << "model: " << model.parameter_count() << " parameters; " << num_threads() << " threads; "
            << sampler.batches_per_epoch() << " batches of " << tc.batch_size << " per epoch\n";

  fs::create_directories(tc.output_dir);
  int64_t start = 0;
  if (args.count("resume")) {
    std::string path = args["resume"].as<std::string>();
    if (path.empty()) path = latest_checkpoint(tc.output_dir);
    DG_CHECK(!path.empty(), "--resume: no checkpoint in ", tc.output_dir);
    H5File f(path, H5File::Mode::Read);
    const DataOrderState s = load_training_checkpoint(
        f, model, optim, rng, {train_set.size(), tc.batch_size, order_seed, 0, 0});
    sampler.set_state(s.epoch, s.cursor);
    // A resumed run uses this run's hyper-parameters (e.g. a longer train.steps).
    optim.options() = AdamWOptions{tc.lr, tc.beta1, tc.beta2, tc.eps, tc.weight_decay};
    start = optim.step_count();
    std::cout << "resumed from " << path << " at step " << start << "\n";
  }
  DG_CHECK(start <= tc.steps, "the checkpoint is at step ", start, ", beyond train.steps = ", tc.steps);

  const auto save = [&](int64_t step) {
    const std::string path = (fs::path(tc.output_dir) / checkpoint_file_name(step)).string();
    save_training_checkpoint(path, model, optim, rng,
                             {train_set.size(), tc.batch_size, order_seed, sampler.epoch(), sampler.cursor()},
                             [&](H5File& f) { write_run_metadata(f, config, config.data.dataset); });
    prune_checkpoints(tc.output_dir, tc.keep_last);
    return path;
  };

  // ---- the loop ----
  JsonlLog log((fs::path(tc.output_dir) / "train_log.jsonl").string(), args.count("resume") ? start : -1);
  StopSignal stop;
  Progress progress("train", tc.steps, start, tc.log_every);
  double loss_sum = 0, data_seconds = 0, step_seconds = 0, window_seconds = 0;
  int64_t loss_count = 0, last_saved = args.count("resume") ? start : -1;
  double first_loss = -1, last_mean = -1;
  int64_t last_mean_steps = 0;
  const auto t_run = Clock::now();
  auto t_window = Clock::now();
  int64_t step = start;
  while (step < tc.steps && !stop.requested()) {
    const auto t0 = Clock::now();
    const TrainBatch batch = train_set.batch(sampler.next_batch());
    const auto t1 = Clock::now();
    const double loss = trainer.step(batch);
    const auto t2 = Clock::now();
    ++step;
    data_seconds += std::chrono::duration<double>(t1 - t0).count();
    step_seconds += std::chrono::duration<double>(t2 - t1).count();
    DG_CHECK(std::isfinite(loss), "the training loss became ", loss, " at step ", step);
    if (first_loss < 0) first_loss = loss;
    loss_sum += loss;
    ++loss_count;
    const double samples_per_s = static_cast<double>(loss_count * tc.batch_size) / seconds_since(t_window);
    progress.update(step, "loss " + fixed(loss_sum / loss_count, 4) + "  " + fixed(samples_per_s, 1) + " samples/s");
    if (step % tc.log_every == 0 || step == tc.steps) {
      window_seconds = seconds_since(t_window);
      last_mean = loss_sum / loss_count;
      last_mean_steps = loss_count;
      JsonRecord r;
      r.add("step", step).add("loss", last_mean).add("lr", tc.lr)
          .add("samples_per_s", static_cast<double>(loss_count * tc.batch_size) / window_seconds);
      if (valid_set && tc.val_every > 0 && step % tc.val_every == 0) {
        const double v = validation_loss(trainer, *valid_set, tc);
        r.add("val_loss", v);
        progress.message("step " + std::to_string(step) + ": validation loss " + fixed(v, 4));
      }
      log.write(r);
      loss_sum = 0;
      loss_count = 0;
      t_window = Clock::now();
    } else if (valid_set && tc.val_every > 0 && step % tc.val_every == 0) {
      const double v = validation_loss(trainer, *valid_set, tc);
      log.write(JsonRecord().add("step", step).add("val_loss", v));
      progress.message("step " + std::to_string(step) + ": validation loss " + fixed(v, 4));
    }
    if (step % tc.checkpoint_every == 0 && step < tc.steps) {
      const std::string path = save(step);
      last_saved = step;
      progress.message("step " + std::to_string(step) + ": checkpoint " + path);
    }
  }
  progress.finish();
  if (step != last_saved) {
    const std::string path = save(step);
    std::cout << (stop.requested() ? "stopped by signal; " : "") << "checkpoint " << path << " (step " << step << ")\n";
  }
  const double total = seconds_since(t_run);
  const int64_t done = step - start;
  if (done > 0) {
    std::cout << "trained " << done << " steps in " << fixed(total, 1) << " s: "
              << fixed(static_cast<double>(done * tc.batch_size) / total, 1) << " samples/s end to end, "
              << fixed(static_cast<double>(done * tc.batch_size) / step_seconds, 1) << " in the model step; data "
              << fixed(100.0 * data_seconds / total, 1) << "% of the time\n";
    if (last_mean >= 0) std::cout << "loss " << fixed(first_loss, 4) << " (first step) -> " << fixed(last_mean, 4)
                                  << " (mean of the last " << last_mean_steps << " steps)\n";
  }
  return stop.requested() ? 130 : 0;
}

cli::Register reg("", "train (the default command; see --help)", run);

}  // namespace
}  // namespace dg
