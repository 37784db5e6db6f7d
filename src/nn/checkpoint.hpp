// HDF5 checkpoints (SPEC §8).
//
//   /                      attrs format = "deepgesture-checkpoint", version = 1, config = JSON
//   /model/<dotted name>   float32, PyTorch's shape (Linear weight = (out, in))
//   /optim                 attrs step, lr, beta1, beta2, eps, weight_decay
//   /optim/exp_avg/<name>, /optim/exp_avg_sq/<name>   AdamW moments
//   /train/rng             int64 (2,): the training Generator's seed and offset (bit-cast)
// Other parts add their own groups (/stats, /skeleton, ...) through the `extra` callback, so
// one atomic write holds everything.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "nn/adamw.hpp"
#include "nn/denoiser.hpp"
#include "tensor/h5.hpp"

DG_NAMESPACE_BEGIN

inline constexpr const char* kCheckpointFormat = "deepgesture-checkpoint";
inline constexpr int64_t kCheckpointVersion = 1;

// Writes the checkpoint atomically (temporary file renamed into place). `optim` and `rng`
// may be null; `extra` is called with the open file to add further groups.
void save_checkpoint(const std::string& path, const Denoiser& model, const AdamW* optim = nullptr,
                     const Generator* rng = nullptr, const std::function<void(H5File&)>& extra = {});

// The root attributes checked (format, version) and the configuration parsed.
DenoiserConfig read_checkpoint_config(const H5File& file);
// Copies /model into `model`. Every missing, unexpected or mis-shaped name is reported in one
// dg::Error, as is a configuration attribute that differs from the model's.
void load_model_weights(const H5File& file, Denoiser& model);
// Builds the model its configuration describes and loads its weights.
std::unique_ptr<Denoiser> load_denoiser(const std::string& path);

// Reads every tensor below `group` into `targets` (name -> tensor to fill), reporting all
// missing, unexpected and mis-shaped names at once (`what` names them: "parameters", ...), and
// refusing a non-finite value by name and index.
void read_named_tensors(const H5File& file, const std::string& group,
                        const std::vector<std::pair<std::string, Tensor>>& targets, const std::string& what);

// (dotted name, value) of every parameter: the targets read_named_tensors fills.
std::vector<std::pair<std::string, Tensor>> model_tensors(const Denoiser& model);

bool has_optimizer_state(const H5File& file);
// Restores moments, step and hyper-parameters; names and shapes checked like the weights.
void load_optimizer_state(const H5File& file, AdamW& optim);
bool has_rng_state(const H5File& file);
void load_rng_state(const H5File& file, Generator& rng);

DG_NAMESPACE_END
