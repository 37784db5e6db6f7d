// Training checkpoints: the model checkpoint (nn/checkpoint.hpp: weights, AdamW moments and
// step, the training Generator) plus the diffusion process the model was trained for and the
// position in the data order, so that a resumed run draws the same batches, timesteps, noise,
// masks and dropout as an uninterrupted one, and the sampler walks the right schedule.
// The layout is documented in docs/checkpoint.md.
//
//   /train/rng          (seed, offset) of the training Generator (nn/checkpoint)
//   /train/data_order   int64 (2,): epoch and batches of it consumed
//   /train              attrs step, n_windows, batch_size, data_seed
//   /diffusion          attrs schedule ("cosine"), steps (T)
#pragma once
#include <functional>
#include <string>

#include "diffusion/schedule.hpp"
#include "diffusion/window_sampler.hpp"
#include "nn/checkpoint.hpp"

DG_NAMESPACE_BEGIN

// The diffusion process a model is trained for: its schedule's kind and length T.
struct DiffusionSpec {
  std::string schedule = "cosine";  // the only kind so far
  int64_t steps = 1000;             // T

  bool operator==(const DiffusionSpec& o) const { return schedule == o.schedule && steps == o.steps; }
  NoiseSchedule make() const;       // a dg::Error for an unknown kind
};

void write_diffusion_spec(H5File& file, const DiffusionSpec& spec);
// The stored process; a checkpoint without /diffusion (written before it was stored, or by
// dg-forward --init) is the reference process, cosine with T = 1000.
DiffusionSpec read_diffusion_spec(const H5File& file);

struct DataOrderState {
  int64_t n_windows = 0, batch_size = 0;
  uint64_t seed = 0;
  int64_t epoch = 0, cursor = 0;
};

// Atomic, like every checkpoint; `extra` adds the caller's groups to the same file.
void save_training_checkpoint(const std::string& path, const Denoiser& model, const AdamW& optim, const Generator& rng,
                              const DiffusionSpec& diffusion, const DataOrderState& order,
                              const std::function<void(H5File&)>& extra = {});

// Restores weights, optimizer and generator in place and returns the stored data order, after
// checking that it describes the same diffusion process, dataset size, batch size and seed as
// `diffusion` and `expected`.
DataOrderState load_training_checkpoint(const H5File& file, Denoiser& model, AdamW& optim, Generator& rng,
                                        const DiffusionSpec& diffusion, const DataOrderState& expected);

DG_NAMESPACE_END
