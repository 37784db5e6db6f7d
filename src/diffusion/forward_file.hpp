// The dg-forward contract (issue 3): run the denoiser on inputs stored in HDF5 and write the
// prediction (and optionally loss and parameter gradients) to HDF5.
//
// Input file: x_t (B, M, D) float32, t (B,) int64, style (B, S), seed (B, N, D), audio
// (B, M, A), text (B, M, V) when the model has text, optional target (B, M, D), optional
// style_keep / seed_keep (B,) explicit condition masks, integer root attribute force_mask.
// Output file: x0_hat (B, M, D); with gradients also loss (scalar, the training loss x0_loss)
// and grad/<dotted name> for every parameter.
#pragma once
#include <string>

#include "nn/denoiser.hpp"
#include "tensor/h5.hpp"

DG_NAMESPACE_BEGIN

// Reads and checks the inputs: every missing dataset and every wrong shape in one dg::Error.
// `target` (may be null) receives the target when the file holds one.
DenoiserInput read_denoiser_input(const H5File& file, const DenoiserConfig& config, Tensor* target);
void write_denoiser_input(H5File& file, const DenoiserInput& in, const Tensor& target);

// Eval mode, no dropout, no random masking. with_grad needs a target in the input. Without
// gradients the forward runs as the sampler runs it (packed weights, fused encoder).
void run_forward_file(const std::string& checkpoint, const std::string& input, const std::string& output,
                      bool with_grad);

DG_NAMESPACE_END
