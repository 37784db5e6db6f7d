// Importing a denoiser trained in PyTorch (DSG's released model000450000.pt, or an OHGesture /
// DeepGesture checkpoint) into a checkpoint dg-sample takes as it is (docs/import.md).
//
// The .pt file is what DSG's TrainLoop.save() writes: the bare state_dict (an OrderedDict of
// nn.Parameters plus three buffers, typically on cuda:N storages). Parameter names are ours
// one to one; OHGesture renames three module prefixes. The model's sizes are read from the
// weight shapes; every name and shape is then checked, and all mismatches are listed in one
// error. The buffers (two references to one sinusoidal table, the rotary frequencies) are
// checked against the formulas our model computes them with, and not stored.
#pragma once
#include <string>

#include "nn/denoiser_config.hpp"

namespace dg {

enum class TorchModelNaming {
  Dsg,          // DiffuseStyleGesture's names (ours)
  DeepGesture,  // OHGesture's: speech_linear_encoder, style_linear_encoder, seed_gesture_linear
};

struct DsgImportOptions {
  std::string checkpoint;  // the .pt state_dict
  std::string stats;       // motion mean/std: a directory (csv, npy or npz) or an HDF5 file
  std::string skeleton;    // any BVH of the skeleton the data was built from
  std::string output;      // the HDF5 checkpoint to write
  TorchModelNaming naming = TorchModelNaming::Dsg;
};

struct DsgImportResult {
  DenoiserConfig config;
  int64_t tensors = 0;     // parameter tensors copied
  int64_t parameters = 0;  // their values
  int64_t buffers = 0;     // buffers checked
};

// Writes options.output atomically; a dg::Error names the file and every mismatch.
DsgImportResult import_torch_denoiser(const DsgImportOptions& options);

}  // namespace dg
