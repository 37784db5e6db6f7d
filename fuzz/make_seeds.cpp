// dg-fuzz-seeds DIR: writes a small valid input per fuzz target into DIR/<target>/, the
// starting corpus of the bounded fuzz runs (the mutations start from well-formed files).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "data/audio_io.hpp"
#include "data/dataset_file.hpp"
#include "nn/checkpoint.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

namespace fs = std::filesystem;

namespace {

void text(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

const char* kBvh =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n\t\tEnd Site\n\t\t{\n"
    "\t\t\tOFFSET 0 5 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 3\nFrame Time: 0.016667\n"
    "0 90 0 0 0 0 1 2 3\n0.5 90 0 1 0 0 1 2 3\n1 90 0 2 0 0 1 2 3\n";

const char* kTextGrid =
    "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 2\ntiers? <exists>\nsize = 1\n"
    "item []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"words\"\n        xmin = 0\n"
    "        xmax = 2\n        intervals: size = 3\n        intervals [1]:\n            xmin = 0\n"
    "            xmax = 0.5\n            text = \"\"\n        intervals [2]:\n            xmin = 0.5\n"
    "            xmax = 1.2\n            text = \"hello\"\n        intervals [3]:\n            xmin = 1.2\n"
    "            xmax = 2\n            text = \"don't\"\n";

const char* kYaml =
    "model:\n  motion_dim: 12\n  n_poses: 22\n  n_seed: 2\n  latent_dim: 32\n  style_latent: 8\n  audio_latent: 8\n"
    "  layers: 1\n  heads: 2\n  ff_size: 32\n  local_heads: 4\n  styles: [A, B, C]\ndiffusion:\n  steps: 100\n"
    "data:\n  dataset: data.h5\n  audio_feature: zeggs-logmel81\n  audio_dim: 5\n  text: false\n"
    "train:\n  batch_size: 8\n  lr: 1e-3\n  steps: 20\n  log_every: 1\n  val_every: 5\n  seed: 3\n";

dg::DenoiserConfig tiny_model() {
  dg::DenoiserConfig c;
  c.motion_dim = 6;
  c.audio_dim = 3;
  c.n_poses = 8;
  c.n_seed = 2;
  c.latent_dim = 8;
  c.style_latent = 2;
  c.audio_latent = 2;
  c.layers = 1;
  c.heads = 2;
  c.ff_size = 8;
  c.local_heads = 2;
  c.attention_window = 4;
  c.max_timesteps = 16;
  c.styles = {"A", "B"};
  return c;
}

void tiny_dataset(const std::string& path) {
  dg::write_h5_atomically(path, [](dg::H5File& f) {
    dg::DatasetHeader h;
    h.windows = {8, 2};
    h.motion_dim = 6;
    h.audio_dim = 3;
    h.audio_feature = "zeggs-logmel81";
    h.styles = {"A", "B"};
    dg::DatasetWriter w(f, h);
    for (int c = 0; c < 2; ++c) {
      dg::PreparedClip clip;
      clip.name = "clip" + std::to_string(c);
      clip.style_index = c;
      clip.style = h.styles[c];
      clip.split = c == 0 ? "train" : "valid";
      clip.motion = dg::FeatureMatrix::Constant(12, 6, 0.5 + c);
      clip.audio = dg::FeatureMatrix::Constant(12, 3, 0.25);
      clip.skeleton.names = {"root"};
      clip.skeleton.parents = {-1};
      clip.skeleton.offsets = {dg::Vec3(0, 0, 0)};
      w.add(clip);
    }
    w.finish();
  });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: dg-fuzz-seeds DIR\n";
    return 2;
  }
  const fs::path dir = argv[1];
  for (const char* t : {"bvh", "npy", "wav", "word_timings", "yaml_config", "h5"}) fs::create_directories(dir / t);
  text(dir / "bvh" / "two_joints.bvh", kBvh);
  dg::write_npy((dir / "npy" / "f4.npy").string(), dg::Shape{2, 3}, {1, 2, 3, 4, 5, 6});
  dg::write_npy((dir / "npy" / "f8.npy").string(), dg::Shape{3}, {1, 2, 3}, true);
  std::vector<float> tone(1600);
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * static_cast<float>((i % 40) / 20.0 - 1.0);
  dg::write_wav((dir / "wav" / "16k.wav").string(), tone, 16000);
  dg::write_wav((dir / "wav" / "22k.wav").string(), std::vector<float>(tone.begin(), tone.begin() + 400), 22050);
  text(dir / "word_timings" / "words.TextGrid", std::string("\x01") + kTextGrid);
  text(dir / "word_timings" / "words.tsv", std::string("\x00", 1) + "0.0\t0.5\thello\n0.5\t1.25\tworld\n");
  text(dir / "yaml_config" / "tiny.yaml", kYaml);
  tiny_dataset((dir / "h5" / "dataset.h5").string());
  dg::Generator init(1);
  dg::Denoiser model(tiny_model(), init);
  dg::save_checkpoint((dir / "h5" / "checkpoint.h5").string(), model);
  std::cout << "seeds written to " << dir.string() << "\n";
  return 0;
}
