// Training checkpoints: the model checkpoint of SPEC §8 (weights, AdamW moments and step, the
// training Generator) plus the position in the data order, so that a resumed run draws the
// same batches, timesteps, noise, masks and dropout as an uninterrupted one.
//
//   /train/rng          (seed, offset) of the training Generator (nn/checkpoint)
//   /train/data_order   int64 (2,): epoch and batches of it consumed
//   /train              attrs step, n_windows, batch_size, data_seed
#pragma once
#include <functional>
#include <string>

#include "diffusion/window_sampler.hpp"
#include "nn/checkpoint.hpp"

DG_NAMESPACE_BEGIN

struct DataOrderState {
  int64_t n_windows = 0, batch_size = 0;
  uint64_t seed = 0;
  int64_t epoch = 0, cursor = 0;
};

// Atomic, like every checkpoint; `extra` adds the caller's groups to the same file.
void save_training_checkpoint(const std::string& path, const Denoiser& model, const AdamW& optim, const Generator& rng,
                              const DataOrderState& order, const std::function<void(H5File&)>& extra = {});

// Restores weights, optimizer and generator in place and returns the stored data order, after
// checking that it describes the same dataset size, batch size and seed as `expected`.
DataOrderState load_training_checkpoint(const H5File& file, Denoiser& model, AdamW& optim, Generator& rng,
                                        const DataOrderState& expected);

DG_NAMESPACE_END
