// dg-forward: the denoiser as a file-to-file function (issue 3), the contract other
// implementations are checked against.
//
//   dg-forward --checkpoint CK.h5 --input IN.h5 --output OUT.h5 [--grad]
//   dg-forward --init CK.h5 [--config CFG.json | --config '{"text_dim": 300}'] [--seed S]
//
// The first form runs the model in eval mode (see nn/forward_file.hpp for the datasets); the
// second writes a freshly initialised checkpoint (PyTorch default initialisation).
#include <cxxopts.hpp>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "nn/checkpoint.hpp"
#include "nn/config_json.hpp"
#include "nn/forward_file.hpp"

namespace {

std::string config_text(const std::string& arg) {
  if (arg.empty()) return "{}";
  if (arg.front() == '{') return arg;
  std::ifstream in(arg);
  DG_CHECK(in, "cannot read the configuration file ", arg);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-forward", "run the denoiser on HDF5 inputs, or create a fresh checkpoint");
  opts.add_options()("checkpoint", "checkpoint (HDF5, SPEC §8)", cxxopts::value<std::string>())(
      "input", "input datasets x_t, t, style, seed, audio[, text, target]", cxxopts::value<std::string>())(
      "output", "output file: x0_hat[, loss, grad/<name>]", cxxopts::value<std::string>())(
      "grad", "also write the smooth-L1 loss against `target` and every parameter gradient")(
      "init", "write a freshly initialised checkpoint to this path", cxxopts::value<std::string>())(
      "config", "model configuration for --init: a JSON file or inline JSON (defaults: SPEC §1)",
      cxxopts::value<std::string>()->default_value(""))(
      "seed", "initialisation seed for --init", cxxopts::value<uint64_t>()->default_value("0"))("h,help", "help");
  auto args = opts.parse(argc, argv);
  if (args.count("help")) {
    std::cout << opts.help() << "\n";
    return 0;
  }
  if (args.count("init")) {
    const std::string path = args["init"].as<std::string>();
    const dg::DenoiserConfig config = dg::config_from_json(config_text(args["config"].as<std::string>()), "--config");
    dg::Generator gen(args["seed"].as<uint64_t>());
    dg::Denoiser model(config, gen);
    dg::save_checkpoint(path, model);
    std::cout << "wrote " << path << " (" << model.parameter_count() << " parameters)\n";
    return 0;
  }
  for (const char* k : {"checkpoint", "input", "output"})
    DG_CHECK(args.count(k), "missing --", k, " (see --help)");
  dg::run_forward_file(args["checkpoint"].as<std::string>(), args["input"].as<std::string>(),
                       args["output"].as<std::string>(), args.count("grad") > 0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dg::cli::guarded("dg-forward", [&] { return run(argc, argv); }); }
