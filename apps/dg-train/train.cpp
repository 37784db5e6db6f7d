// dg-train CONFIG.yaml [--set section.key=value ...] [--resume[=CKPT] | --overwrite] [--threads N]
//
// The training run: reads the dataset's train and valid splits, then loops over shuffled
// drop-last batches (trainer.hpp does the step), with a progress display, a JSONL log
// (train.output_dir/train_log.jsonl), validation every train.val_every steps, checkpoints
// every train.checkpoint_every steps and on SIGINT/SIGTERM (keeping the last train.keep_last),
// and an exact --resume. A run folder that holds another run is never reused silently.
//
// Under mpirun (or srun) with N processes it is one data-parallel run (train/distributed.hpp):
// each rank steps its share of every batch; rank 0 alone prints, validates and writes the log
// and the checkpoints, which are those of one process and resume at any rank count.
#include <cxxopts.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "config.hpp"
#include "diffusion/checkpoint_files.hpp"
#include "diffusion/train_checkpoint.hpp"
#include "diffusion/trainer.hpp"
#include "jsonl.hpp"
#include "mpi/world.hpp"
#include "progress.hpp"
#include "stop_signal.hpp"
#include "tensor/atomic_file.hpp"
#include "run_options.hpp"
#include "tensor/threads.hpp"
#include "train/emotion_seeds.hpp"
#include "train/training_run.hpp"
#include "tensor/timing.hpp"

namespace dg {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Which speech features the model learns from, when dg-prepare made them with WavLM: the mode
// and the WavLM file's SHA-256, so dg-sample can refuse another WavLM file.
void copy_wavlm_record(const H5File& data, H5File& ck) {
  for (const char* name : {"wavlm_mode", "wavlm_sha256", "wavlm_file"})
    if (data.has_attr("/", name)) ck.set_attr("/", name, data.attr_string("/", name));
}

// The sampler needs these to turn outputs back into motion; they travel in every checkpoint.
void write_run_metadata(H5File& ck, const Config& config, const std::string& dataset_path) {
  // The diffusion process is written by save_training_checkpoint (/diffusion).
  ck.set_attr("/", "run_config", to_yaml(config));
  ck.set_attr("/", "audio_feature", config.data.audio_feature);
  ck.set_attr("/", "audio_normalization", config.data.audio_normalization);
  // How to sample this model (the config's sample section): dg-sample's defaults for it.
  const SampleConfig& s = config.sample;
  if (s.steps > 0) ck.set_attr("/", "sample_steps", s.steps);  // else dg-sample's own default
  ck.set_attr("/", "sample_eta", s.eta);
  ck.set_attr("/", "sample_guidance", s.guidance);
  ck.set_attr("/", "sample_guide_against", s.guide_against);
  ck.set_attr("/", "sample_smooth_window", s.smooth_window);
  ck.set_attr("/", "sample_smooth_order", s.smooth_order);
  H5File data(dataset_path, H5File::Mode::Read);
  for (const char* group : {"/stats", "/skeleton"})
    if (data.exists(group)) ck.copy_from(data, group, group);
  // How the dataset's features were made (speech gain, feature kind, fps), for the sampler.
  if (data.has_attr("/", "config")) ck.set_attr("/", "dataset_config", data.attr_string("/", "config"));
  if (data.has_attr("/", "fps")) ck.set_attr("/", "fps", data.attr_double("/", "fps"));
  copy_wavlm_record(data, ck);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The files of an earlier run in `dir`: its checkpoints and its log ("" when there are none).
std::string earlier_run(const std::string& dir) {
  const auto checkpoints = list_checkpoints(dir);
  std::string found;
  if (!checkpoints.empty())
    found = std::to_string(checkpoints.size()) + " checkpoint" + (checkpoints.size() > 1 ? "s" : "") + " (newest " +
            fs::path(checkpoints.back().path).filename().string() + ")";
  if (fs::exists(fs::path(dir) / "train_log.jsonl")) found += (found.empty() ? "" : " and ") + std::string("train_log.jsonl");
  return found;
}

// --overwrite: the earlier run's checkpoints and log go, nothing else in the folder.
void remove_earlier_run(const std::string& dir) {
  for (const CheckpointFile& c : list_checkpoints(dir)) fs::remove(c.path);
  fs::remove(fs::path(dir) / "train_log.jsonl");
}

const cli::Usage kUsage{
    "CONFIG.yaml [--set section.key=value ...] [--resume[=CKPT] | --overwrite] [--threads N]",
    {"dg-train configs/quickstart.yaml --set data.dataset=data/synthetic/dataset.h5",
     "dg-train configs/zeroeggs.yaml --set data.dataset=zeggs.h5 --set train.output_dir=runs/zeggs",
     "dg-train configs/zeroeggs.yaml --set train.output_dir=runs/zeggs --resume",
     "dg-train configs/zeroeggs.yaml --print-config"},
    "The configuration has the sections model, diffusion, data and train; every key, its default and its range\n"
    "are listed in docs/configuration.md, and --print-config prints the keys with their effective values.\n"
    "The run folder (train.output_dir) gets config.yaml (the effective configuration), train_log.jsonl\n"
    "and ckpt-<step>.h5. A folder that already holds a run is refused unless --resume continues it or\n"
    "--overwrite replaces it."};

int train(const cxxopts::ParseResult& args, const std::vector<std::string>& overrides, Communicator& ranks);

int run(int argc, char** argv) {
  std::cout << std::unitbuf;  // progress goes to stderr: keep both streams in order in a log
  const std::vector<std::string> overrides = cli::take_set_options(argc, argv);
  cxxopts::Options opts("dg-train", "train the gesture diffusion model on a dg-prepare dataset");
  opts.add_options()("c,config", "YAML run configuration (or give it as the first argument)",
                     cxxopts::value<std::string>())(
      "set", "override one key, e.g. --set train.batch_size=16 (repeatable)")(
      "resume", "continue exactly from the newest checkpoint in train.output_dir, or from --resume=CKPT",
      cxxopts::value<std::string>()->implicit_value(""), "CKPT")(
      "overwrite", "replace the run in train.output_dir (its checkpoints and log are deleted)")(
      "print-config", "print the effective configuration (every key) and exit")(
      "collective-timeout", "under mpirun: seconds a rank waits for the others before ending the job (a rank died "
      "or hangs); must exceed a validation and a checkpoint", cxxopts::value<double>()->default_value("600"), "S");
  cli::add_threads_option(opts, "", "", "worker threads (overrides train.threads; 0 = all cores)");
  opts.parse_positional({"config"});
  auto args = cli::parse(opts, argc, argv, kUsage);
  const std::unique_ptr<Communicator> ranks = join_world(args["collective-timeout"].as<double>());
  if (ranks->size() == 1) return train(args, overrides, *ranks);
  try {
    return train(args, overrides, *ranks);
  } catch (const std::exception& e) {  // the other ranks must not wait for this one
    std::fprintf(stderr, "dg-train: error (rank %d of %d): %s\n", ranks->rank(), ranks->size(), e.what());
    ranks->abort(dynamic_cast<const cli::UsageError*>(&e) ? cli::kExitUsage : cli::kExitError);
  }
  return cli::kExitError;  // not reached: abort() ends the process
}

int train(const cxxopts::ParseResult& args, const std::vector<std::string>& overrides, Communicator& ranks) {
  const bool root = ranks.rank() == 0;  // prints and writes the run folder
  if (!root) std::cout.setstate(std::ios::badbit);  // the other ranks print only their errors
  DG_USAGE_CHECK(args.count("config"), "give the configuration: dg-train CONFIG.yaml (e.g. configs/quickstart.yaml)");
  DG_USAGE_CHECK(!(args.count("resume") && args.count("overwrite")), "--resume and --overwrite exclude each other");
  std::vector<std::string> all_overrides = overrides;
  if (args.count("threads")) {
    cli::apply_threads_option(args);
    all_overrides.push_back("train.threads=" + std::to_string(args["threads"].as<int>()));
  }
  const Config config = load_config(args["config"].as<std::string>(), all_overrides);
  const TrainConfig& tc = config.train;
  if (args.count("print-config")) {
    std::cout << "# effective configuration (" << config.source << ")\n" << to_yaml(config) << std::flush;
    return 0;
  }
  DG_USAGE_CHECK(tc.threads <= cli::max_threads(), config.source, ": train.threads = ", tc.threads,
                 " is more than 4 threads per core on this machine; use at most ", cli::max_threads(), " (0 = all cores)");
  if (tc.threads > 0) set_num_threads(static_cast<int>(tc.threads));

  // ---- the run folder: never reuse another run's silently ----
  const std::string earlier = earlier_run(tc.output_dir);
  DG_CHECK(earlier.empty() || args.count("resume") || args.count("overwrite"), tc.output_dir, " already holds a run (",
           earlier, "): continue it with --resume, replace it with --overwrite, or set another train.output_dir");
  std::string resume_from;
  if (args.count("resume")) {
    resume_from = args["resume"].as<std::string>();
    if (resume_from.empty()) resume_from = latest_checkpoint(tc.output_dir);
    DG_CHECK(!resume_from.empty(), "--resume: no checkpoint in ", tc.output_dir);
    DG_CHECK(fs::is_regular_file(resume_from), "--resume=", resume_from, ": no such checkpoint file");
  }

  // ---- data ----
  DG_CHECK(!config.data.dataset.empty(), config.source, ": data.dataset is not set");
  DG_CHECK(fs::exists(config.data.dataset), config.data.dataset, ": no such dataset (data.dataset in ", config.source,
           "). Make it with `dg-prepare TAKES_DIR -o ", config.data.dataset, "` from BVH + WAV takes, or for the "
           "synthetic quick-start set with `dg-prepare --synthetic data/synthetic/takes -o ", config.data.dataset,
           "` (scripts/quickstart.sh does both the data and the training)");
  const DenoiserConfig mc = config.denoiser();
  const DatasetHeader info = WindowDataset::read_header(config.data.dataset);
  // Every mismatch between the configuration and the dataset at once, each with its key.
  std::vector<std::string> problems;
  const auto expect = [&](bool ok, const std::string& message) {
    if (!ok) problems.push_back(message);
  };
  const std::string& ds = config.data.dataset;
  expect(info.motion_dim == mc.motion_dim, ds + ": motion features are " + std::to_string(info.motion_dim) +
                                               "-d but model.motion_dim is " + std::to_string(mc.motion_dim));
  expect(info.audio_dim == mc.audio_dim, ds + ": speech features are " + std::to_string(info.audio_dim) +
                                             "-d but data.audio_dim is " + std::to_string(mc.audio_dim));
  expect(!mc.has_text() || info.text_dim == mc.text_dim, ds + ": text features are " + std::to_string(info.text_dim) +
                                                             "-d but data.text_dim is " + std::to_string(mc.text_dim));
  expect(info.windows.window >= mc.n_poses, ds + ": windows of " + std::to_string(info.windows.window) +
                                                " frames are shorter than model.n_poses = " + std::to_string(mc.n_poses));
  expect(info.audio_feature == config.data.audio_feature, ds + ": speech feature '" + info.audio_feature +
                                                              "' but data.audio_feature is '" + config.data.audio_feature + "'");
  if (!problems.empty()) {
    std::string all = "the configuration does not fit the dataset (" + config.source + "):";
    for (const std::string& p : problems) all += "\n  - " + p;
    DG_FAIL(all);
  }
  const auto t_load = Clock::now();
  const DataLoading loading = parse_data_loading(config.data.load);
  const AudioNormalization audio_norm = parse_audio_normalization(config.data.audio_normalization);
  const WindowDataset train_set(config.data.dataset, "train", mc.styles, mc.n_poses, mc.has_text(), loading, audio_norm);
  std::unique_ptr<WindowDataset> valid_set;
  if (tc.val_every > 0 && root)  // rank 0 alone validates
    valid_set = std::make_unique<WindowDataset>(config.data.dataset, "valid", mc.styles, mc.n_poses, mc.has_text(),
                                                loading, audio_norm);
  std::cout << "dataset " << config.data.dataset << ": " << train_set.size() << " train windows"
            << (valid_set ? ", " + std::to_string(valid_set->size()) + " valid" : std::string())
            << (train_set.streaming() ? " (streamed per batch, " : " (in memory, ") << train_set.clip_bytes() / 1048576
            << " MiB of clips; opened in " << fixed(seconds_since(t_load), 1) << " s)\n";
  expect(!valid_set || valid_set->size() > 0,
         ds + ": the valid split is empty (set train.val_every: 0, or rebuild with a valid split: dg-prepare --help)");
  expect(train_set.size() >= tc.batch_size, ds + ": " + std::to_string(train_set.size()) +
                                                " train windows, fewer than train.batch_size = " +
                                                std::to_string(tc.batch_size) + " (lower it, e.g. --set train.batch_size=" +
                                                std::to_string(std::max<int64_t>(1, train_set.size())) + ")");
  if (!problems.empty()) {
    std::string all = problems.size() == 1 ? problems[0] : std::to_string(problems.size()) + " problems:";
    if (problems.size() > 1)
      for (const std::string& p : problems) all += "\n  - " + p;
    DG_FAIL(all);
  }

  // ---- model, optimizer, generators, data order (train/training_run) ----
  const TrainingRunOptions run_options = training_run_options(config);
  TrainingRun run_state(mc, run_options, train_set, &ranks);
  std::cout << "model: " << run_state.model.parameter_count() << " parameters; " << num_threads() << " threads; "
            << run_state.sampler.batches_per_epoch() << " batches of " << tc.batch_size << " per epoch; products in "
            << precision_name(effective_precision(run_options.precision)) << "\n";
  if (const std::string note = precision_fallback_note(run_options.precision); !note.empty())
    std::cout << "train.precision: " << note << "\n";
  {
    // The rate schedule and the weight average in one line, so a log says how the run was optimised.
    const LrSchedule& ls = run_options.lr_schedule;
    std::cout << "optimizer: AdamW, lr " << tc.lr << ", " << lr_decay_name(ls.decay);
    if (ls.decay == LrDecay::Cosine) std::cout << " to " << tc.lr * ls.final_fraction << " at step " << ls.steps;
    if (ls.warmup_steps > 0) std::cout << " after " << ls.warmup_steps << " warm-up steps";
    if (tc.ema_decay > 0) std::cout << "; checkpoints hold the weights averaged with decay " << tc.ema_decay;
    std::cout << "\n";
  }

  // Each emotion's mean seed travels in every checkpoint: dg-sample starts clip 0 from it.
  // Only rank 0 writes checkpoints, so only rank 0 reads every window for them.
  const Tensor emotion_seeds = root ? emotion_seed_means(train_set, mc.n_seed, mc.style_dim()) : Tensor();  // (S, N, D)

  if (ranks.size() > 1) {
    const Share share = batch_share(tc.batch_size, 0, ranks.size());
    std::cout << ranks.size() << " ranks (MPI): shares of " << share.count << (tc.batch_size % ranks.size() ? " or " +
              std::to_string(share.count - 1) : std::string()) << " of each batch of " << tc.batch_size << "\n";
  }
  ranks.barrier();  // every rank has looked at the run folder before rank 0 changes it

  if (root) {
    fs::create_directories(tc.output_dir);
    if (args.count("overwrite") && !earlier.empty()) {
      remove_earlier_run(tc.output_dir);
      std::cout << "--overwrite: removed the earlier run in " << tc.output_dir << " (" << earlier << ")\n";
    }
    remove_stale_temporaries(tc.output_dir);  // of an earlier run killed mid-write
  }
  int64_t start = 0;
  if (!resume_from.empty()) {
    // A resumed run uses this run's hyper-parameters (e.g. a longer train.steps).
    run_state.resume(H5File(resume_from, H5File::Mode::Read));
    start = run_state.optim.step_count();
    const auto all = list_checkpoints(tc.output_dir);
    DG_CHECK(all.empty() || all.back().step <= start, "--resume=", resume_from, ": ", tc.output_dir,
             " has a later checkpoint (", fs::path(all.back().path).filename().string(), ") that this run would "
             "overwrite; resume from the newest (--resume) or set another train.output_dir");
    std::cout << "resumed from " << resume_from << " at step " << start << "\n";
  }
  const std::string config_file = (fs::path(tc.output_dir) / "config.yaml").string();
  if (root)
    write_file_atomically(config_file, "# the effective configuration of this run (" + config.source +
                                           " with the command line's --set)\n" + to_yaml(config));
  std::cout << "configuration: " << config_file << "\n";
  DG_CHECK(start <= tc.steps, "the checkpoint is at step ", start, ", beyond train.steps = ", tc.steps);

  const auto save = [&](int64_t step) {
    const std::string path = (fs::path(tc.output_dir) / checkpoint_file_name(step)).string();
    DG_CHECK(ranks.same_on_all(parameter_checksum(run_state.optim)), "step ", step,
             ": the ranks' weights differ (the gradient sums did not give every rank the same values)");
    if (!root) return path;
    run_state.save(path, [&](H5File& f) {
      write_run_metadata(f, config, config.data.dataset);
      f.write(kEmotionSeedsPath, emotion_seeds);
    });
    prune_checkpoints(tc.output_dir, tc.keep_last, step);
    return path;
  };

  // ---- the loop ----
  const auto validate = [&] {
    const auto averaged = run_state.averaged_weights();  // the model the checkpoints hold
    return validation_loss(run_state.trainer, *valid_set, tc.batch_size, tc.val_batches, static_cast<uint64_t>(tc.seed));
  };
  std::optional<JsonlLog> log;
  if (root) log.emplace((fs::path(tc.output_dir) / "train_log.jsonl").string(), !resume_from.empty() ? start : -1);
  StopSignal stop;
  bool stopping = false;  // a signal reached this rank or, under mpirun, any rank
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> quiet(root ? nullptr : std::fopen("/dev/null", "w"), std::fclose);
  Progress progress("train", tc.steps, start, tc.log_every, root ? stderr : quiet.get());
  double loss_sum = 0, data_seconds = 0, step_seconds = 0, window_seconds = 0;
  int64_t loss_count = 0, last_saved = !resume_from.empty() ? start : -1;
  double first_loss = -1, last_mean = -1;
  int64_t last_mean_steps = 0;
  const auto t_run = Clock::now();
  auto t_window = Clock::now();
  int64_t step = start;
  while (step < tc.steps && !(stopping = ranks.any(stop.requested()))) {
    const TrainStep timed = run_state.step();
    const double loss = timed.loss;
    ++step;
    data_seconds += timed.data_seconds;
    step_seconds += timed.step_seconds;
    DG_CHECK(std::isfinite(loss), "the training loss became ", loss, " at step ", step, " (", config.source,
             "): lower train.lr (", tc.lr, "), or check ", config.data.dataset, " for NaN or extreme values");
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
      r.add("step", step).add("loss", last_mean).add("lr", timed.lr)
          .add("samples_per_s", static_cast<double>(loss_count * tc.batch_size) / window_seconds);
      if (root && valid_set && tc.val_every > 0 && step % tc.val_every == 0) {
        const double v = validate();
        r.add("val_loss", v);
        progress.message("step " + std::to_string(step) + ": validation loss " + fixed(v, 4));
      }
      if (log) log->write(r);
      loss_sum = 0;
      loss_count = 0;
      t_window = Clock::now();
    } else if (root && valid_set && tc.val_every > 0 && step % tc.val_every == 0) {
      const double v = validate();
      log->write(JsonRecord().add("step", step).add("val_loss", v));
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
    std::cout << (stopping || stop.requested() ? "stopped by signal; " : "") << "checkpoint " << path << " (step " << step << ")\n";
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
  return stopping || stop.requested() ? cli::kExitInterrupted : 0;
}

cli::Register reg("", "train (the default command; see --help)", run);

}  // namespace
}  // namespace dg
