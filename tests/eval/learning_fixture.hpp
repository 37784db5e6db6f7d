// Inputs for `dg-eval learning` runs made on the spot: a small synthetic dataset (the generator of
// `dg-prepare --synthetic`, short takes, built by the real dataset builder) and a checkpoint with
// that dataset's statistics and skeleton (random weights unless the caller trains one).
#pragma once
#include <filesystem>
#include <string>

#include "../apps/sample_fixture.hpp"
#include "data/clip_sources.hpp"
#include "data/dataset_builder.hpp"
#include "data/synthetic_dataset.hpp"
#include "tensor/h5.hpp"

namespace dgtest {

// DIR/takes/{train,valid}/... and DIR/dataset.h5; returns the dataset's path.
inline std::string write_learning_dataset(const std::string& dir, double seconds = 6, int train_takes = 1) {
  dg::SyntheticOptions o;
  o.seconds = seconds;
  o.train_takes_per_style = train_takes;
  o.valid_takes_per_style = 1;
  const std::string takes = dir + "/takes", out = dir + "/dataset.h5";
  dg::write_synthetic_dataset(takes, o);
  dg::build_dataset(dg::scan_trimmed_folder(takes), dg::DatasetBuildOptions{}, out);
  return out;
}

// A random tiny 1141-d model (tiny_sampling_config) carrying `dataset`'s statistics and skeleton,
// as dg-train writes them.
inline void write_checkpoint_for(const std::string& dataset, const std::string& path, uint64_t seed = 5) {
  dg::H5File d(dataset, dg::H5File::Mode::Read);
  const dg::NormStats stats = dg::read_norm_stats(d, "/stats/motion");
  const dg::Skeleton skeleton = dg::read_skeleton(d, "/skeleton");
  dg::Generator init(seed);
  dg::Denoiser model(tiny_sampling_config(), init);
  dg::save_checkpoint(path, model, nullptr, nullptr, [&](dg::H5File& f) {
    f.set_attr("/", "audio_feature", std::string("zeggs-logmel81"));
    dg::write_norm_stats(f, "/stats/motion", stats);
    dg::write_skeleton(f, "/skeleton", skeleton);
  });
}

}  // namespace dgtest
