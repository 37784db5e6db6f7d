// dg-forward: the denoiser as a file-to-file function, the contract other implementations are
// checked against.
//
//   dg-forward --checkpoint CK.h5 --input IN.h5 --output OUT.h5 [--grad]
//   dg-forward --init CK.h5 [--config RUN.yaml | CFG.json | '{"text_dim": 300}'] [--seed S]
//
// The first form runs the model in eval mode (see diffusion/forward_file.hpp for the datasets); the
// second writes a freshly initialised checkpoint (PyTorch default initialisation).
#include <cxxopts.hpp>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "config.hpp"
#include "nn/checkpoint.hpp"
#include "nn/config_json.hpp"
#include "diffusion/forward_file.hpp"

namespace {

bool is_yaml(const std::string& path) {
  for (const char* ext : {".yaml", ".yml"})
    if (path.size() > std::string(ext).size() && path.compare(path.size() - std::string(ext).size(), std::string::npos, ext) == 0)
      return true;
  return false;
}

// The model configuration: the defaults, a JSON object (inline or a file), or the `model` and
// `data` sections of a dg-train YAML run configuration.
dg::DenoiserConfig model_config(const std::string& arg) {
  if (arg.empty()) return dg::config_from_json("{}", "--config");
  if (is_yaml(arg)) return dg::load_config(arg).denoiser();
  if (arg.front() == '{') return dg::config_from_json(arg, "--config");
  std::ifstream in(arg);
  DG_CHECK(in, "--config ", arg, ": cannot read the configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  return dg::config_from_json(ss.str(), arg);
}

const dg::cli::Usage kUsage{
    "--checkpoint CK.h5 --input IN.h5 --output OUT.h5 [--grad] | --init CK.h5 [--config CFG] [--seed S]",
    {"dg-forward --checkpoint ck.h5 --input inputs.h5 --output outputs.h5 --grad",
     "dg-forward --init fresh.h5 --config configs/quickstart.yaml",
     "dg-forward --init fresh.h5 --config '{\"text_dim\": 300}'"},
    "IN.h5 holds the datasets x_t, t, style, seed, audio (and text, target for --grad); OUT.h5 gets x0_hat\n"
    "(and loss, grad/<parameter name>). The checkpoint layout is in docs/checkpoint.md."};

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-forward", "run the denoiser on HDF5 inputs, or create a fresh checkpoint");
  opts.add_options()("checkpoint", "checkpoint (HDF5)", cxxopts::value<std::string>(), "CK.h5")(
      "input", "input datasets x_t, t, style, seed, audio[, text, target]", cxxopts::value<std::string>(), "IN.h5")(
      "output", "output file: x0_hat[, loss, grad/<name>]", cxxopts::value<std::string>(), "OUT.h5")(
      "grad", "also write the smooth-L1 loss against `target` and every parameter gradient")(
      "init", "write a freshly initialised checkpoint to this path", cxxopts::value<std::string>(), "CK.h5")(
      "config", "model configuration for --init: a dg-train YAML run configuration, a JSON file or inline JSON "
                "(default: the DSG model)", cxxopts::value<std::string>(), "CFG");
  dg::cli::add_seed_option(opts, "initialisation seed for --init", "0");
  dg::cli::add_threads_option(opts);
  const auto args = dg::cli::parse(opts, argc, argv, kUsage);
  dg::cli::apply_threads_option(args);
  if (args.count("init")) {
    for (const char* k : {"checkpoint", "input", "output", "grad"})
      DG_USAGE_CHECK(!args.count(k), "--init writes a fresh checkpoint; --", k, " belongs to the forward pass");
    const std::string path = args["init"].as<std::string>();
    const dg::DenoiserConfig config = model_config(args.count("config") ? args["config"].as<std::string>() : "");
    dg::Generator gen(args["seed"].as<uint64_t>());
    dg::Denoiser model(config, gen);
    dg::save_checkpoint(path, model);
    std::cout << "wrote " << path << " (" << model.parameter_count() << " parameters)\n";
    return 0;
  }
  DG_USAGE_CHECK(!args.count("config"), "--config applies to --init only (a checkpoint carries its configuration)");
  for (const char* k : {"checkpoint", "input", "output"})
    DG_USAGE_CHECK(args.count(k), "missing --", k, " (see --help)");
  dg::run_forward_file(args["checkpoint"].as<std::string>(), args["input"].as<std::string>(),
                       args["output"].as<std::string>(), args.count("grad") > 0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dg::cli::guarded("dg-forward", [&] { return run(argc, argv); }); }
