// The run configuration of the programs: one YAML file with the sections model, diffusion, data
// and train, plus `--set section.key=value` overrides from the command line.
//
// Parsing is strict: an unknown section or key, a value of the wrong type and a value out of
// range are errors that name the key and where it came from (file and line, or the --set
// argument). Omitted keys keep the defaults below, which are the reference values (docs/configuration.md lists them).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "nn/denoiser_config.hpp"

namespace dg {

struct DiffusionConfig {
  int64_t steps = 1000;              // T
  std::string schedule = "cosine";   // the only schedule of the reference
};

struct DataConfig {
  std::string dataset;                   // HDF5 file written by dg-prepare (relative to the working directory)
  // What the dataset's speech features are (its audio_feature attribute): "precomputed" (e.g.
  // WavLM-Large, 1024-d) or "zeggs-logmel81" (the built-in 81-d log-mel + energy).
  std::string audio_feature = "precomputed";
  int64_t audio_dim = 1024;              // A: the model's audio input width
  bool text = false;                     // fastText word vectors (DeepGesture) or none (DSG)
  int64_t text_dim = 300;                // V when text is on
  // How dg-train holds a split: "memory" (read once), "stream" (read each batch's windows from
  // the file) or "auto" (memory up to 2 GiB of clips, stream beyond).
  std::string load = "auto";
  // "zscore": speech features normalised with the dataset's /stats/audio in training and
  // sampling (the statistics travel in the checkpoint); "none": fed as stored (DSG's reference).
  std::string audio_normalization = "none";
};

struct TrainConfig {
  int64_t batch_size = 300;
  double lr = 3e-5;
  std::string lr_decay = "constant";  // constant | cosine (to lr_final at the last step)
  double lr_final = 0;                // cosine: the rate at train.steps
  int64_t warmup_steps = 0;           // linear warm-up to lr over the first steps
  double weight_decay = 0.0;
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;  // AdamW
  int64_t steps = 450000;
  double p_style_mask = 0.1;  // Bernoulli probability of dropping the style, per sample
  double p_seed_mask = 0.1;   // ... and, independently, the seed
  double ema_decay = 0;       // > 0: checkpoints hold an exponential moving average of the weights
  double velocity_loss = 0;   // weight of the frame-difference term of the loss (0 = the reference's x0 loss)
  int64_t seed = 0;           // data order, timesteps, noise, masks, dropout, initialisation
  // "bf16": mixed precision, the Linear products with bf16 inputs and float32 sums (float32
  // master weights, AdamW moments, LayerNorm, softmax, losses); float32 where the CPU lacks
  // AVX512-BF16. Validation runs in float32 either way.
  std::string precision = "float32";
  int64_t threads = 0;        // 0 = DG_THREADS or all cores
  int64_t log_every = 100;    // plain progress lines / JSONL records
  int64_t val_every = 5000;   // validation loss (0 = never)
  int64_t val_batches = 4;    // batches of the valid split per validation
  int64_t checkpoint_every = 10000;
  int64_t keep_last = 3;      // checkpoints kept in output_dir
  std::string output_dir = "runs/zeroeggs";
};

// How this model is best sampled: dg-train records these in every checkpoint, and dg-sample and
// dg-eval use them wherever their command line does not set the option. The defaults are the
// programs' own (the reference's sampler).
struct SampleConfig {
  int64_t steps = 0;                      // DDIM steps; 0 = dg-sample's default (50, at most diffusion.steps)
  double eta = 0;                         // DDIM η (0 = deterministic, 1 = ancestral noise level)
  double guidance = 1;                    // γ of --guidance (1 = one conditional pass)
  std::string guide_against = "style+seed";  // style+seed | style | silence
  int64_t smooth_window = 15;             // Savitzky–Golay window in 20 fps frames (odd), 0 = no smoothing
  int64_t smooth_order = 2;               // its polynomial order
};

struct Config {
  DenoiserConfig model;
  DiffusionConfig diffusion;
  DataConfig data;
  TrainConfig train;
  SampleConfig sample;
  std::string source;  // where it was read from, for messages

  // The model configuration with the input widths that the data section implies.
  DenoiserConfig denoiser() const;
};

// Reads a YAML file, then applies overrides of the form "train.batch_size=16" in order.
Config load_config(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from YAML text; `source` names it in errors (a file name, "checkpoint ck.h5").
Config parse_config(const std::string& yaml_text, const std::string& source,
                    const std::vector<std::string>& overrides = {});
// Applies one "section.key=value" override to an already valid configuration and re-validates.
void apply_override(Config& config, const std::string& assignment);

// Every key of every section, in a stable order; parse_config(to_yaml(c)) == c.
std::string to_yaml(const Config& config);

}  // namespace dg
