// dg-train as a program: a tiny dataset in the dg-prepare layout, exact resume through the
// checkpoint files, SIGTERM writes a checkpoint, configuration errors name key and file.
#include <catch2/catch.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "config.hpp"
#include "run_program.hpp"
#include "sample_job.hpp"
#include "tensor/threads.hpp"
#include "tiny_dataset.hpp"
#include "data/dataset_file.hpp"
#include "nn/checkpoint.hpp"
#include "tensor/h5.hpp"

using namespace dg;
using dgtest::write_tiny_dataset;
namespace fs = std::filesystem;

namespace {

std::string tiny_config(const std::string& dataset) {
  return "model:\n  motion_dim: 12\n  n_poses: 22\n  n_seed: 2\n  latent_dim: 32\n  style_latent: 8\n"
         "  audio_latent: 8\n  layers: 1\n  heads: 2\n  ff_size: 32\n  local_heads: 4\n  styles: [A, B, C]\n"
         "data:\n  dataset: " + dataset + "\n  audio_feature: zeggs-logmel81\n  audio_dim: 5\n"
         "train:\n  batch_size: 8\n  lr: 1e-3\n  steps: 20\n  log_every: 1\n  val_every: 5\n  val_batches: 1\n"
         "  checkpoint_every: 4\n  keep_last: 2\n  seed: 3\n";
}

std::vector<std::string> losses_of(const std::string& log) {
  std::ifstream in(log);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l.substr(0, l.find(", \"samples_per_s\"")));
  return out;
}

struct Dir {
  fs::path path;
  explicit Dir(const std::string& name) : path(fs::path(DG_BINARY_DIR) / "test_tmp" / name) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

}  // namespace

TEST_CASE("dg-train: 20 steps straight equal 10 + --resume + 10 (losses and weights)", "[dg-train]") {
  const Dir dir("dg_train_resume");
  write_tiny_dataset(dir / "data.h5");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const std::string cfg = "--config " + (dir / "tiny.yaml");
  const auto a = dgtest::run_program("dg-train", cfg + " --set train.output_dir=" + (dir / "a"));
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  // The effective configuration goes into the run folder, not onto the terminal.
  CHECK_THAT(a.output, Catch::Contains("configuration: " + (dir / "a/config.yaml")) && !Catch::Contains("batch_size: 8"));
  CHECK(load_config(dir / "a/config.yaml").train.batch_size == 8);
  const auto b1 = dgtest::run_program("dg-train", cfg + " --set train.output_dir=" + (dir / "b") + " --set train.steps=10");
  INFO(b1.output);
  REQUIRE(b1.exit_code == 0);
  const auto b2 = dgtest::run_program("dg-train", cfg + " --set train.output_dir=" + (dir / "b") + " --resume");
  INFO(b2.output);
  REQUIRE(b2.exit_code == 0);
  CHECK_THAT(b2.output, Catch::Contains("resumed from") && Catch::Contains("at step 10"));

  const auto la = losses_of(dir / "a/train_log.jsonl"), lb = losses_of(dir / "b/train_log.jsonl");
  REQUIRE(la.size() >= 20);
  CHECK(la == lb);  // every step's loss and every validation loss, exactly
  // Final weights equal exactly; the last 2 checkpoints are kept.
  H5File fa(dir / "a/ckpt-00000020.h5", H5File::Mode::Read), fb(dir / "b/ckpt-00000020.h5", H5File::Mode::Read);
  const auto names = fa.datasets_below("/model");
  REQUIRE(!names.empty());
  CHECK(names == fb.datasets_below("/model"));
  for (const auto& n : names) {
    INFO(n);
    CHECK(fa.read(n).to_vector() == fb.read(n).to_vector());
  }
  CHECK(fs::exists(dir / "a/ckpt-00000016.h5"));
  CHECK_FALSE(fs::exists(dir / "a/ckpt-00000012.h5"));
  // The checkpoint carries what the sampler needs.
  CHECK(fa.read_f64("/stats/motion/mean").size() == 12);
  CHECK(fa.read_strings("/skeleton/names") == std::vector<std::string>{"Hips", "Spine"});
  CHECK_THAT(fa.attr_string("/", "run_config"), Catch::Contains("batch_size: 8"));
  CHECK(fa.attr_string("/", "audio_feature") == "zeggs-logmel81");
  CHECK(fa.attr_double("/", "fps") == 20.0);
  // Each emotion's mean seed (S, N, D), for the sampler's first clip: finite, not all zero.
  const Tensor seeds = fa.read("/sampling/emotion_seeds");
  REQUIRE(seeds.ndim() == 3);
  CHECK(seeds.dim(2) == 12);
  double size = 0;
  for (int64_t i = 0; i < seeds.numel(); ++i) {
    REQUIRE(std::isfinite(seeds[i]));
    size += std::fabs(seeds[i]);
  }
  CHECK(size > 0);
}

TEST_CASE("dg-train: train.lr_decay cosine logs each step's rate, and a resumed run continues the curve", "[dg-train]") {
  const Dir dir("dg_train_lr_decay");
  write_tiny_dataset(dir / "data.h5");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const std::string cfg = "--config " + (dir / "tiny.yaml") +
                          " --set train.lr_decay=cosine --set train.lr_final=1e-4 --set train.warmup_steps=4";
  const auto a = dgtest::run_program("dg-train", cfg + " --set train.output_dir=" + (dir / "a"));
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  CHECK_THAT(a.output, Catch::Contains("optimizer: AdamW, lr 0.001, cosine to 0.0001 at step 20 after 4 warm-up steps\n"));
  const auto b1 = dgtest::run_program("dg-train", cfg + " --set train.output_dir=" + (dir / "b") + " --set train.steps=10");
  REQUIRE(b1.exit_code == 0);
  const auto b2 = dgtest::run_program("dg-train", cfg + " --set train.output_dir=" + (dir / "b") + " --resume");
  INFO(b2.output);
  REQUIRE(b2.exit_code == 0);
  // The first ten steps of b ran with train.steps = 10, so their rates differ from a's; from
  // step 11 on b's rates are a's (the same schedule of 20 steps).
  std::ifstream in(dir / "a/train_log.jsonl"), in_b(dir / "b/train_log.jsonl");
  std::vector<double> rates, rates_b;
  for (std::string l; std::getline(in, l);) rates.push_back(std::stod(l.substr(l.find("\"lr\": ") + 6)));
  for (std::string l; std::getline(in_b, l);) rates_b.push_back(std::stod(l.substr(l.find("\"lr\": ") + 6)));
  REQUIRE(rates.size() == 20);
  REQUIRE(rates_b.size() == 20);
  for (int step = 1; step <= 20; ++step) {
    INFO("step " << step);
    const double expected = step <= 4 ? 1e-3 * step / 4
                                      : 1e-4 + 0.9e-3 * 0.5 * (1 + std::cos(M_PI * (step - 4) / 16.0));
    CHECK(rates[step - 1] == Approx(expected).epsilon(1e-9));
    if (step > 10) CHECK(rates_b[step - 1] == Approx(expected).epsilon(1e-9));
  }
  CHECK(rates[19] == Approx(1e-4).epsilon(1e-9));
  CHECK(rates_b[9] == Approx(1e-4).epsilon(1e-9));  // b's first part ended its own 10-step curve
}

namespace {
std::vector<std::vector<real>> group_values(const std::string& file, const std::string& group) {
  H5File f(file, H5File::Mode::Read);
  std::vector<std::vector<real>> out;
  for (const auto& n : f.datasets_below(group)) out.push_back(f.read(n).to_vector());
  return out;
}
}  // namespace

TEST_CASE("dg-train: train.ema_decay checkpoints the averaged weights beside the live ones, which train as without it",
          "[dg-train]") {
  const Dir dir("dg_train_ema");
  write_tiny_dataset(dir / "data.h5");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const std::string cfg = "--config " + (dir / "tiny.yaml");
  const std::string ema = " --set train.ema_decay=0.8";
  const auto run = [&](const std::string& args) {
    const auto r = dgtest::run_program("dg-train", cfg + args);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return r.output;
  };
  CHECK_THAT(run(" --set train.output_dir=" + (dir / "plain")), Catch::Contains("optimizer: AdamW, lr 0.001, constant\n"));
  CHECK_THAT(run(ema + " --set train.output_dir=" + (dir / "ema")),
             Catch::Contains("optimizer: AdamW, lr 0.001, constant; checkpoints hold the weights averaged with decay 0.8\n"));
  // 10 steps with the average, resumed for 10 more with it; and resumed without it / with it
  // after 10 steps the other way.
  run(ema + " --set train.output_dir=" + (dir / "ema_resumed") + " --set train.steps=10");
  run(ema + " --set train.output_dir=" + (dir / "ema_resumed") + " --resume");
  run(ema + " --set train.output_dir=" + (dir / "ema_then_plain") + " --set train.steps=10");
  run(" --set train.output_dir=" + (dir / "ema_then_plain") + " --resume");
  run(" --set train.output_dir=" + (dir / "plain_then_ema") + " --set train.steps=10");
  run(ema + " --set train.output_dir=" + (dir / "plain_then_ema") + " --resume");
  const std::string last = "/ckpt-00000020.h5";
  const auto plain = group_values(dir / "plain" + last, "/model");
  REQUIRE(!plain.empty());
  // The average does not change training: the live weights are the plain run's, bit for bit.
  CHECK(group_values(dir / "ema" + last, "/train/weights") == plain);
  CHECK(group_values(dir / "ema_then_plain" + last, "/model") == plain);
  CHECK(group_values(dir / "plain_then_ema" + last, "/train/weights") == plain);
  // /model is the average: not the live weights, and a resumed run continues it exactly.
  const auto averaged = group_values(dir / "ema" + last, "/model");
  CHECK(averaged != plain);
  CHECK(group_values(dir / "ema_resumed" + last, "/model") == averaged);
  CHECK(group_values(dir / "ema_resumed" + last, "/train/weights") == plain);
  // An average started at step 10 differs from one started at step 0; a plain checkpoint has no
  // live-weights group.
  CHECK(group_values(dir / "plain_then_ema" + last, "/model") != averaged);
  H5File fe(dir / "ema" + last, H5File::Mode::Read), fp(dir / "plain" + last, H5File::Mode::Read);
  CHECK(fe.attr_double("/train", "ema_decay") == 0.8);
  CHECK_FALSE(fp.exists("/train/weights"));
  // The losses are the same (training), the validation losses are the average's.
  CHECK(losses_of(dir / "plain/train_log.jsonl") == losses_of(dir / "ema/train_log.jsonl"));
  const auto validation = [](const std::string& log) {
    std::ifstream in(log);
    std::vector<double> v;
    for (std::string l; std::getline(in, l);)
      if (l.find("\"val_loss\": ") != std::string::npos) v.push_back(std::stod(l.substr(l.find("\"val_loss\": ") + 12)));
    return v;
  };
  const auto vp = validation(dir / "plain/train_log.jsonl"), ve = validation(dir / "ema/train_log.jsonl");
  REQUIRE(vp.size() == 4);
  REQUIRE(ve.size() == 4);
  int differing_validation = 0;
  for (size_t i = 0; i < vp.size(); ++i) differing_validation += vp[i] != ve[i];
  CHECK(differing_validation == 4);
}

TEST_CASE("dg-train: SIGTERM stops with a checkpoint that resumes", "[dg-train]") {
  const Dir dir("dg_train_signal");
  write_tiny_dataset(dir / "data.h5");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const std::string exe = std::string(DG_BINARY_DIR) + "/dg-train", cfg = dir / "tiny.yaml",
                    out = "train.output_dir=" + (dir / "run");
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(exe.c_str(), exe.c_str(), "--config", cfg.c_str(), "--set", out.c_str(), "--set", "train.steps=100000",
          "--set", "train.checkpoint_every=100000", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for a few logged steps, then ask it to stop.
  const std::string log = dir / "run/train_log.jsonl";
  for (int i = 0; i < 600 && losses_of(log).size() < 3; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  const auto files = fs::directory_iterator(dir.path / "run");
  int checkpoints = 0;
  for (const auto& e : files) checkpoints += e.path().extension() == ".h5";
  CHECK(checkpoints == 1);
  const auto r = dgtest::run_program("dg-train", "--config " + cfg + " --set " + out + " --set train.steps=" +
                                                     std::to_string(losses_of(log).size() + 2) + " --resume");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}

TEST_CASE("dg-train: configuration errors name the key and the file", "[dg-train]") {
  const Dir dir("dg_train_errors");
  std::ofstream(dir / "bad.yaml") << "train:\n  batch_size: 8\n  learning_rate: 1\n";
  const auto r = dgtest::run_program("dg-train", "--config " + (dir / "bad.yaml"));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("bad.yaml:3") && Catch::Contains("train.learning_rate"));
  const auto s = dgtest::run_program("dg-train", "--config " + (dir / "bad.yaml") + " --set train.batch_size=-1");
  CHECK(s.exit_code == 1);
  const auto m = dgtest::run_program("dg-train", "");
  CHECK(m.exit_code == 2);  // a usage error
  CHECK_THAT(m.output, Catch::Contains("dg-train CONFIG.yaml"));
}

TEST_CASE("dg-train: the quick-start configuration learns on the synthetic dataset", "[dg-train]") {
  // A shortened quick start: dg-prepare --synthetic (fewer, shorter takes) and configs/quickstart.yaml
  // with fewer steps; the logged training loss must fall to at most half its start.
  const Dir dir("dg_train_synthetic");
  const auto prep = dgtest::run_program(
      "dg-prepare", "--synthetic " + (dir / "takes") + " --train-takes=1 --valid-takes=1 --seconds=8 -o " + (dir / "data.h5"));
  INFO(prep.output);
  REQUIRE(prep.exit_code == 0);
  const auto r = dgtest::run_program(
      "dg-train", "--config " + std::string(DG_SOURCE_DIR) + "/configs/quickstart.yaml --set data.dataset=" +
                      (dir / "data.h5") + " --set train.output_dir=" + (dir / "run") +
                      " --set train.steps=30 --set train.batch_size=4 --set train.log_every=5 --set train.val_every=0");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::ifstream in(dir / "run/train_log.jsonl");
  std::vector<double> losses;
  for (std::string l; std::getline(in, l);) {
    const auto at = l.find("\"loss\": ");
    if (at != std::string::npos) losses.push_back(std::stod(l.substr(at + 8)));
  }
  REQUIRE(losses.size() == 6);
  INFO("loss " << losses.front() << " -> " << losses.back());
  CHECK(losses.back() <= 0.5 * losses.front());
}

TEST_CASE("dg-train: a folder holding a run is refused unless --resume or --overwrite", "[dg-train]") {
  const Dir dir("dg_train_reuse");
  write_tiny_dataset(dir / "data.h5");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const std::string cfg = (dir / "tiny.yaml") + " --set train.output_dir=" + (dir / "run");  // the config as argument
  const auto first = dgtest::run_program("dg-train", cfg + " --set train.steps=20 --set train.checkpoint_every=10");
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  const auto log_before = losses_of(dir / "run/train_log.jsonl");
  REQUIRE(fs::exists(dir / "run/ckpt-00000020.h5"));

  // A fresh run of 5 steps into the same folder: refused, the old run untouched.
  const auto again = dgtest::run_program("dg-train", cfg + " --set train.steps=5");
  INFO(again.output);
  CHECK(again.exit_code == 1);
  CHECK_THAT(again.output, Catch::Contains("already holds a run") && Catch::Contains("ckpt-00000020.h5") &&
                               Catch::Contains("--resume") && Catch::Contains("--overwrite"));
  CHECK(fs::exists(dir / "run/ckpt-00000020.h5"));
  CHECK(losses_of(dir / "run/train_log.jsonl") == log_before);

  // --overwrite replaces it: its own checkpoint survives the rotation, the old ones are gone.
  const auto over = dgtest::run_program("dg-train", cfg + " --set train.steps=5 --overwrite");
  INFO(over.output);
  REQUIRE(over.exit_code == 0);
  CHECK(fs::exists(dir / "run/ckpt-00000005.h5"));
  CHECK_FALSE(fs::exists(dir / "run/ckpt-00000020.h5"));
  CHECK_FALSE(fs::exists(dir / "run/ckpt-00000010.h5"));
  CHECK(losses_of(dir / "run/train_log.jsonl").size() == 5);  // the new run's 5 steps only

  // Resuming from an older checkpoint while a newer one exists would overwrite it: refused.
  REQUIRE(dgtest::run_program("dg-train", cfg + " --set train.steps=8 --resume").exit_code == 0);
  REQUIRE(fs::exists(dir / "run/ckpt-00000008.h5"));
  const auto branch = dgtest::run_program("dg-train", cfg + " --set train.steps=12 --resume=" + (dir / "run/ckpt-00000005.h5"));
  CHECK(branch.exit_code == 1);
  CHECK_THAT(branch.output, Catch::Contains("later checkpoint (ckpt-00000008.h5)"));
  CHECK(fs::exists(dir / "run/ckpt-00000008.h5"));

  // Not a configuration file: a folder.
  const auto folder = dgtest::run_program("dg-train", "--config " + dir.path.string());
  CHECK(folder.exit_code == 1);
  CHECK_THAT(folder.output, Catch::Contains("is a folder; give the YAML configuration file"));
}

TEST_CASE("dg-train: a missing dataset says how to make it", "[dg-train]") {
  const Dir dir("dg_train_nodata");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "absent.h5");
  const auto r = dgtest::run_program("dg-train", (dir / "tiny.yaml") + " --set train.output_dir=" + (dir / "run"));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("absent.h5: no such dataset") && Catch::Contains("dg-prepare --synthetic") &&
                           Catch::Contains("scripts/quickstart.sh"));
}

TEST_CASE("dg-train -> dg-sample: a 100-step model is sampled with its own schedule", "[dg-train][dg-sample]") {
  const Dir dir("dg_train_schedule");
  const auto prep = dgtest::run_program("dg-prepare", "--synthetic " + (dir / "takes") +
                                                          " --train-takes 1 --valid-takes 1 --seconds 5 -o " + (dir / "data.h5"));
  INFO(prep.output);
  REQUIRE(prep.exit_code == 0);
  const auto train = dgtest::run_program(
      "dg-train", std::string(DG_SOURCE_DIR) + "/configs/quickstart.yaml --set data.dataset=" + (dir / "data.h5") +
                      " --set train.output_dir=" + (dir / "run") + " --set diffusion.steps=100 --set train.steps=2" +
                      " --set train.batch_size=4 --set train.val_every=0 --set train.log_every=1" +
                      " --set sample.guidance=1.5 --set sample.steps=20");  // values of its own, whatever the quick start's
  INFO(train.output);
  REQUIRE(train.exit_code == 0);
  const std::string ck = dir / "run/ckpt-00000002.h5";
  {
    H5File f(ck, H5File::Mode::Read);
    CHECK(f.attr_int("/diffusion", "steps") == 100);
    CHECK(f.attr_string("/diffusion", "schedule") == "cosine");
    // The quick start's sample section (with the guidance set above), recorded for the sampler.
    CHECK(f.attr_double("/", "sample_eta") == 1.0);
    CHECK(f.attr_double("/", "sample_guidance") == 1.5);
    CHECK(f.attr_string("/", "sample_guide_against") == "silence");
    CHECK(f.attr_int("/", "sample_smooth_window") == 7);
    CHECK(f.attr_int("/", "sample_steps") == 20);
  }
  const std::string speech = dir / "takes/valid/042_Neutral_1.wav";
  const std::string common = "--checkpoint " + ck + " --audio " + speech + " --emotion Neutral --seed 3 --threads 2 --no-progress";
  const auto a = dgtest::run_program("dg-sample", common + " --sampler ddpm --out " + (dir / "a.bvh"));
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  CHECK_THAT(a.output, Catch::Contains("x 100 ddpm steps"));  // ddpm walks the model's whole T = 100
  // The checkpoint's recommendations, said once (η and the steps are DDIM's: not applied to ddpm).
  CHECK_THAT(a.output, Catch::Contains("sampling with --guidance 1.5, --guide-against silence, --smooth-window 7") &&
                           Catch::Contains("recommends"));
  const auto too_many = dgtest::run_program("dg-sample", common + " --sampler ddpm --steps 101 --out " + (dir / "x.bvh"));
  CHECK(too_many.exit_code == 1);
  CHECK_THAT(too_many.output, Catch::Contains("trained for a 100-step diffusion; use at most 100 steps"));
  const auto ddim = dgtest::run_program("dg-sample", common + " --out " + (dir / "d.bvh"));
  CHECK_THAT(ddim.output, Catch::Contains("x 20 ddim steps"));  // the default sampler, the recommended steps
  CHECK_THAT(ddim.output, Catch::Contains("sampling with --steps 20, --eta 1, --guidance 1.5"));
  const auto thirty = dgtest::run_program("dg-sample", common + " --steps 30 --out " + (dir / "g.bvh"));
  CHECK_THAT(thirty.output, Catch::Contains("x 30 ddim steps"));  // the command line wins

  // The same job in-process with the stored schedule gives the same bytes; with the 1000-step
  // schedule dg-sample used to assume, other bytes.
  set_num_threads(2);
  SamplingModel m = load_sampling_model(ck);
  REQUIRE(m.schedule.steps() == 100);
  SampleJob job;
  job.audio = speech;
  job.emotion = "Neutral";
  job.seed = 3;
  job.out = dir / "b.bvh";
  SampleSettings settings;
  settings.sampler = {SamplerKind::Ddpm, 100, 0.0};
  settings.progress = false;
  settings = resolve_settings(m, settings);  // what dg-sample does: the recommendations where unset
  CHECK(settings.guidance == 1.5);
  CHECK(settings.guide_against == GuideAgainst::Silence);
  CHECK(settings.sampler.eta == 0.0);
  CHECK((settings.smooth && settings.smooth_window == 7 && settings.smooth_order == 2));
  run_sample_job(m, job, settings);
  const auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(bytes(dir / "b.bvh") == bytes(dir / "a.bvh"));
  m.diffusion.steps = 1000;
  m.schedule = cosine_schedule(1000);
  job.out = dir / "c.bvh";
  run_sample_job(m, job, settings);
  CHECK(bytes(dir / "c.bvh") != bytes(dir / "a.bvh"));
  // What the command line gives wins over the recommendation.
  SampleSettings given;
  given.given.guidance = given.given.smoothing = true;
  given.smooth = false;
  const SampleSettings kept = resolve_settings(m, given);
  CHECK(kept.guidance == 1.0);
  CHECK(!kept.smooth);
  CHECK(kept.sampler.eta == 1.0);  // DDIM (the default sampler) takes the recommended η
  CHECK(kept.sampler.steps == 20);  // and its steps
  // Recorded steps that do not fit the model's diffusion: refused, naming the attribute.
  {
    H5File f(ck, H5File::Mode::ReadWrite);
    f.set_attr("/", "sample_steps", int64_t{500});
    f.close();
  }
  const auto bad = dgtest::run_program("dg-sample", common + " --out " + (dir / "x.bvh"));
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.output, Catch::Contains(ck) && Catch::Contains("attribute sample_steps (500) exceeds the 100 steps"));
  CHECK(!fs::exists(dir / "x.bvh"));
}

TEST_CASE("dg-train: a batch larger than the train split is refused with the key to change", "[dg-train]") {
  const Dir dir("dg_train_batch");
  write_tiny_dataset(dir / "data.h5");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const auto r = dgtest::run_program("dg-train", (dir / "tiny.yaml") + " --set train.output_dir=" + (dir / "run") +
                                                     " --set train.batch_size=100 --set data.audio_dim=7");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  // The configuration's mismatch is reported before the data is read; the batch after.
  CHECK_THAT(r.output, Catch::Contains("speech features are 5-d but data.audio_dim is 7"));
  const auto b = dgtest::run_program("dg-train", (dir / "tiny.yaml") + " --set train.output_dir=" + (dir / "run") +
                                                     " --set train.batch_size=100");
  INFO(b.output);
  CHECK(b.exit_code == 1);
  CHECK_THAT(b.output, Catch::Contains("45 train windows, fewer than train.batch_size = 100") &&
                           Catch::Contains("--set train.batch_size=45"));
  CHECK_FALSE(fs::exists(dir / "run/train_log.jsonl"));
}

TEST_CASE("dg-forward --init takes a dg-train YAML configuration", "[dg-train]") {
  const Dir dir("dg_forward_yaml");
  std::ofstream(dir / "tiny.yaml") << tiny_config(dir / "data.h5");
  const auto r = dgtest::run_program("dg-forward", "--init " + (dir / "fresh.h5") + " --config " + (dir / "tiny.yaml"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  H5File f(dir / "fresh.h5", H5File::Mode::Read);
  const DenoiserConfig c = read_checkpoint_config(f);
  CHECK(c.latent_dim == 32);
  CHECK(c.motion_dim == 12);
  CHECK(c.audio_dim == 5);
  CHECK(c.styles == std::vector<std::string>{"A", "B", "C"});
}
