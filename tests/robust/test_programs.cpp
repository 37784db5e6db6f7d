// The programs given malformed files: exit 1 or 2 with a message naming the file or key,
// no signal, and no output file (see robust_util.hpp: expect_program_fails).
#include <hdf5.h>

#include <cmath>

#include "apps/sample_fixture.hpp"
#include "apps/tiny_dataset.hpp"
#include "robust_util.hpp"
#include "tensor/npy.hpp"

using namespace dgtest;

namespace {

std::string deep_bvh(int depth) {
  std::string s = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  for (int i = 1; i < depth; ++i) s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  return s + "MOTION\nFrames: 1\nFrame Time: 0.05\n0 0 0\n";
}

std::string one_joint_bvh(const std::string& frame_time, const std::string& row) {
  return "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation "
         "Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: " + frame_time + "\n" + row + "\n";
}

std::string train_config(const std::string& dataset, const std::string& out_dir, const std::string& model_extra = "") {
  return "model:\n  motion_dim: 12\n  n_poses: 22\n  n_seed: 2\n  latent_dim: 32\n  style_latent: 8\n"
         "  audio_latent: 8\n  layers: 1\n  heads: 2\n  ff_size: 32\n  local_heads: 4\n  styles: [A, B, C]\n" +
         model_extra + "data:\n  dataset: " + dataset + "\n  audio_feature: zeggs-logmel81\n  audio_dim: 5\n"
         "train:\n  batch_size: 4\n  lr: 1e-3\n  steps: 2\n  log_every: 1\n  val_every: 0\n"
         "  checkpoint_every: 1\n  keep_last: 5\n  seed: 3\n  output_dir: " + out_dir + "\n";
}

}  // namespace

TEST_CASE("dg-prepare features: malformed BVH files", "[robust][programs][dg-prepare]") {
  const Scratch d("prog_bvh");
  const std::string out = d / "out.npy";
  write_text(d / "deep.bvh", deep_bvh(100000));
  expect_program_fails("dg-prepare", "features " + (d / "deep.bvh") + " -o " + out, d / "deep.bvh", out);
  write_text(d / "slow.bvh", one_joint_bvh("1e9", "0 0 0 0 0 0"));
  expect_program_fails("dg-prepare", "features " + (d / "slow.bvh") + " -o " + out, d / "slow.bvh", out);
  write_text(d / "nan.bvh", one_joint_bvh("0.05", "0 0 0 nan 0 0"));
  expect_program_fails("dg-prepare", "features " + (d / "nan.bvh") + " -o " + out, d / "nan.bvh", out);
  write_text(d / "cut.bvh", one_joint_bvh("0.05", "0 0 0").substr(0, 60));
  expect_program_fails("dg-prepare", "features " + (d / "cut.bvh") + " -o " + out, d / "cut.bvh", out);
  write_text(d / "empty.bvh", "");
  expect_program_fails("dg-prepare", "features " + (d / "empty.bvh") + " -o " + out, d / "empty.bvh", out);
  expect_program_fails("dg-prepare", "features " + (d / "missing.bvh") + " -o " + out, d / "missing.bvh", out);
}

TEST_CASE("dg-prepare bvh: malformed .npy features", "[robust][programs][dg-prepare]") {
  const Scratch d("prog_npy");
  const std::string out = d / "out.bvh";
  const auto npy = [&](const std::string& name, const std::string& shape, size_t bytes) {
    std::string h = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + shape + "), }\n";
    std::string s = std::string("\x93NUMPY\x01\x00", 8);
    s.push_back(static_cast<char>(h.size() & 0xff));
    s.push_back(static_cast<char>(h.size() >> 8));
    write_text(d / name, s + h + std::string(bytes, '\0'));
    return d / name;
  };
  expect_program_fails("dg-prepare", "bvh " + npy("neg.npy", "-41, 1141", 41 * 1141 * 4) + " -o " + out, "neg.npy", out);
  expect_program_fails("dg-prepare", "bvh " + npy("huge.npy", "1000000000000, 1141", 1024) + " -o " + out, "huge.npy", out);
  expect_program_fails("dg-prepare", "bvh " + npy("e23.npy", "100000000000000000000000, 1141", 64) + " -o " + out,
                       "e23.npy", out);
  expect_program_fails("dg-prepare", "bvh " + npy("narrow.npy", "4, 10", 160) + " -o " + out, "narrow.npy", out);
  dg::write_npy(d / "nan.npy", dg::Shape{2, 1141}, std::vector<double>(2 * 1141, NAN));
  expect_program_fails("dg-prepare", "bvh " + (d / "nan.npy") + " -o " + out, "nan.npy", out);
}

TEST_CASE("dg-prepare dataset: a folder with one broken take names it and --strict stops there", "[robust][programs][dg-prepare]") {
  const Scratch d("prog_dataset");
  const auto syn = run_program("dg-prepare", "--synthetic " + (d / "syn") + " --train-takes 1 --valid-takes 0 --seconds 6");
  INFO(syn.output);
  REQUIRE(syn.exit_code == 0);
  // Replace one take's motion with a hierarchy 100,000 joints deep.
  std::string victim;
  for (const auto& e : fs::recursive_directory_iterator(d.path / "syn"))
    if (e.path().extension() == ".bvh") victim = e.path().string();
  REQUIRE(!victim.empty());
  write_text(victim, deep_bvh(100000));
  const std::string out = d / "data.h5";
  expect_program_fails("dg-prepare", (d / "syn") + " --strict -o " + out, fs::path(victim).filename().string(), out);
}

TEST_CASE("dg-train: absurd model sizes in the YAML are refused at once, naming the key", "[robust][programs][dg-train]") {
  const Scratch d("prog_train_cfg");
  write_tiny_dataset(d / "data.h5");
  for (const std::string key : {"latent_dim: 1000000000", "ff_size: 100000000000", "layers: 100000000",
                                "max_timesteps: 1000000000000"}) {
    const std::string name = key.substr(0, key.find(':'));
    // The key must replace the one in the base config: a YAML map may not repeat it.
    std::string cfg = train_config(d / "data.h5", d / "run");
    const size_t at = cfg.find("  " + name + ":");
    if (at != std::string::npos) cfg.erase(at, cfg.find('\n', at) - at + 1);
    cfg.insert(cfg.find("  styles:"), "  " + key + "\n");
    write_text(d / "big.yaml", cfg);
    expect_program_fails("dg-train", "--config " + (d / "big.yaml"), name, d / "run/ckpt-00000001.h5");
  }
}

// Sets every value of one float dataset of an existing file (HDF5's C API: our writers refuse
// non-finite values, a file edited or written by another tool need not).
static void overwrite_floats(const std::string& path, const std::string& dataset, float value) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(file >= 0);
  const hid_t ds = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  REQUIRE(ds >= 0);
  const hid_t space = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  const std::vector<float> v(static_cast<size_t>(n), value);
  CHECK(H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  H5Sclose(space);
  H5Dclose(ds);
  REQUIRE(H5Fclose(file) >= 0);
}

TEST_CASE("dg-train: a loss that becomes NaN names the step, the configuration, train.lr and the dataset",
          "[robust][programs][dg-train]") {
  // A training clip holding NaN after dg-prepare (its statistics are finite): the loss of the
  // first step that samples it is NaN.
  const Scratch d("prog_train_nan");
  const std::string poisoned = d / "nan.h5";
  write_tiny_dataset(poisoned);
  for (int c = 0; c < 5; ++c) overwrite_floats(poisoned, "/clips/clip" + std::to_string(c) + "/motion", NAN);
  write_text(d / "c.yaml", train_config(poisoned, d / "run"));
  expect_program_fails("dg-train", "--config " + (d / "c.yaml"),
                       {"the training loss became nan at step 1", d / "c.yaml", "train.lr (0.001)", poisoned},
                       d / "run/ckpt-00000001.h5");
}

TEST_CASE("dg-prepare: NaN or inf in a clip's features is refused naming the clip, key, frame and dimension",
          "[robust][dg-prepare]") {
  const Scratch d("writer_nan");
  dg::H5File f(d / "out.h5", dg::H5File::Mode::Create);
  dg::DatasetHeader h;
  h.windows = {4, 2};
  h.motion_dim = 3;
  h.audio_dim = 2;
  h.audio_feature = "zeggs-logmel81";
  h.styles = {"A"};
  dg::DatasetWriter w(f, h);
  dg::PreparedClip clip;
  clip.name = "take1";
  clip.style = "A";
  clip.style_index = 0;
  clip.split = "train";
  clip.source = "take1.bvh";
  clip.motion = dg::FeatureMatrix::Constant(8, 3, 0.5);
  clip.audio = dg::FeatureMatrix::Constant(8, 2, 0.25);
  clip.skeleton.names = {"root"};
  clip.skeleton.parents = {-1};
  clip.skeleton.offsets = {dg::Vec3(0, 0, 0)};
  clip.motion(5, 2) = NAN;
  expect_error([&] { w.add(clip); }, {"take1.bvh", "/clips/take1/motion", "nan", "frame 5, dimension 2"});
  clip.motion(5, 2) = 0;
  clip.audio(1, 0) = INFINITY;
  expect_error([&] { w.add(clip); }, {"take1.bvh", "/clips/take1/audio", "inf", "frame 1, dimension 0"});
}

TEST_CASE("dg-sample: a checkpoint with a NaN weight or a broken file is named", "[robust][programs][dg-sample]") {
  const Scratch d("prog_sample");
  write_speech(d / "speech.wav", 1.0);
  const std::string out = d / "out.bvh";
  const std::string fast = " --sampler ddim --steps 2 --threads 2 --no-progress --emotion Happy --audio " + (d / "speech.wav") +
                           " --out " + out;
  write_sampling_checkpoint(d / "ok.h5");
  fs::copy_file(d / "ok.h5", d / "cut.h5");
  fs::resize_file(d / "cut.h5", fs::file_size(d / "cut.h5") / 2);
  expect_program_fails("dg-sample", "--checkpoint " + (d / "cut.h5") + fast, "cut.h5", out);
  write_text(d / "text.h5", "not hdf5");
  expect_program_fails("dg-sample", "--checkpoint " + (d / "text.h5") + fast, "text.h5", out);
  // A corrupt global heap: libhdf5 1.10.8 alone would loop forever reading the configuration.
  const std::string heap = with_global_heap_object(d / "ok.h5", d / "heap.h5", 0, 0);
  expect_program_fails("dg-sample", "--checkpoint " + heap + fast, "the global heap collection", out);
  write_text(d / "short.wav", "RIFF");
  expect_program_fails("dg-sample", "--checkpoint " + (d / "ok.h5") + " --sampler ddim --steps 2 --no-progress --emotion Happy"
                       " --audio " + (d / "short.wav") + " --out " + out, "short.wav", out);
}

TEST_CASE("options: a value that does not parse is named with its option in every program", "[robust][programs][options]") {
  // Subcommands with their own --help parse through cli::parse_options too (they used to print
  // cxxopts' "Argument 'abc' failed to parse").
  expect_program_fails("dg-render", "x.bvh -o x.mp4 --crf abc", "--crf: 'abc'");
  expect_program_fails("dg-eval", "learning --steps abc", "--steps: 'abc'");
  expect_program_fails("dg-eval", "fgd a.npy b.npy --json", "json");
  expect_program_fails("dg-prepare", "words x.wav -o x.tsv --asr-max-piece abc", "--asr-max-piece: 'abc'");
  expect_program_fails("dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --steps=abc", "--steps: 'abc'");
  expect_program_fails("dg-train", "--config c.yaml --threads abc", "--threads: 'abc'");
}

// Errors that used to name neither the file, the dataset key nor the option (issue 12): each
// case is a program run that must fail naming every needle, leaving no output.
TEST_CASE("messages name the file, dataset key or option to change", "[robust][programs]") {
  const Scratch d("prog_messages");
  // Statistics of the wrong width, in a file of their own and in a checkpoint.
  dg::NormStats narrow;
  narrow.mean.assign(10, 0.0);
  narrow.std.assign(10, 1.0);
  dg::write_h5_atomically(d / "stats10.h5", [&](dg::H5File& f) { dg::write_norm_stats(f, "/stats/motion", narrow); });
  write_sampling_checkpoint(d / "wide.h5", false, 5, 0,
                            [&](dg::H5File& f) { dg::write_norm_stats(f, "/stats/motion", narrow); });
  write_sampling_checkpoint(d / "nanstats.h5", true, 5, 0);
  overwrite_floats(d / "nanstats.h5", "/stats/motion/mean", NAN);  // float32 NaN read back as float64
  dg::write_npy(d / "normalised.npy", dg::Shape{4, dg::kZeggsMotionDim}, std::vector<double>(4 * dg::kZeggsMotionDim, 0.0));
  write_speech(d / "speech.wav", 1.0);
  write_speech(d / "short.wav", 0.2);
  const auto syn = run_program("dg-prepare", "--synthetic " + (d / "takes") + " --train-takes 1 --valid-takes 0 --seconds 6");
  INFO(syn.output);
  REQUIRE(syn.exit_code == 0);

  struct Case {
    std::string program, args;
    std::vector<std::string> needles;
    std::string output;
  };
  const std::string sample = " --sampler ddim --steps 2 --no-progress --emotion Happy --audio " + (d / "speech.wav") +
                             " --out " + (d / "out.bvh");
  const std::vector<Case> cases = {
      {"dg-sample", "--checkpoint " + (d / "wide.h5") + sample,
       {d / "wide.h5:/stats/motion", "10 dimensions", "model.motion_dim"}, d / "out.bvh"},
      {"dg-sample", "--checkpoint " + (d / "nanstats.h5") + sample, {d / "nanstats.h5:/stats/motion/mean", "nan"},
       d / "out.bvh"},
      {"dg-prepare", "bvh " + (d / "normalised.npy") + " --assume normalised --stats " + (d / "stats10.h5") + " -o " +
                         (d / "out.bvh"),
       {"--stats " + (d / "stats10.h5:/stats/motion"), "10 dimensions", "normalised.npy"}, d / "out.bvh"},
      {"dg-prepare", "audio " + (d / "short.wav") + " -o " + (d / "out.npy"),
       {d / "short.wav", "400 ms", "--no-zeggs-loudnorm"}, d / "out.npy"},
      {"dg-prepare", "audio " + (d / "speech.wav") + " --fps 0 -o " + (d / "out.npy"), {"--fps"}, d / "out.npy"},
      {"dg-prepare", "audio " + (d / "speech.wav") + " --fps nan -o " + (d / "out.npy"), {"--fps"}, d / "out.npy"},
      {"dg-prepare", (d / "takes") + " --window 0 -o " + (d / "out.h5"), {"--window"}, d / "out.h5"},
      {"dg-prepare", (d / "takes") + " --stride 0 -o " + (d / "out.h5"), {"--stride"}, d / "out.h5"},
      {"dg-prepare", (d / "takes") + " --fps 0 -o " + (d / "out.h5"), {"--fps"}, d / "out.h5"},
  };
  for (const Case& c : cases) expect_program_fails(c.program, c.args, c.needles, c.output);
}
