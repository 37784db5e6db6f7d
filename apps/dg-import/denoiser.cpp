// dg-import dsg|deepgesture MODEL.pt --stats DIR --skeleton ANY.bvh -o OUT.h5: a PyTorch-trained
// denoiser (DSG's released model000450000.pt, or an OHGesture checkpoint) as a checkpoint
// dg-sample takes as it is.
#include <cxxopts.hpp>
#include <cstdio>

#include "cli.hpp"
#include "dsg_import.hpp"
#include "tensor/error.hpp"

namespace {

int run(int argc, char** argv, dg::TorchModelNaming naming, const char* name) {
  const std::string program = std::string("dg-import ") + name;
  cxxopts::Options opts(program, naming == dg::TorchModelNaming::Dsg
                                     ? "import DiffuseStyleGesture's PyTorch state_dict (e.g. model000450000.pt)"
                                     : "import an OHGesture (DeepGesture) PyTorch state_dict");
  opts.add_options()
    ("input", "the .pt state_dict (zip or legacy PyTorch format)", cxxopts::value<std::string>())
    ("stats", "motion normalisation statistics: a directory with mean/std as .npz, .npy or .csv "
              "(optionally prefixed dsg_), or a dg-prepare dataset .h5", cxxopts::value<std::string>())
    ("skeleton", "any BVH of the skeleton the training data used (e.g. a ZeroEGGS take)", cxxopts::value<std::string>())
    ("o,output", "the checkpoint to write (.h5)", cxxopts::value<std::string>());
  opts.parse_positional({"input"});
  const dg::cli::Usage usage{
      "MODEL.pt --stats DIR --skeleton TAKE.bvh -o OUT.h5",
      {program + " model000450000.pt --stats dsg_stats/ --skeleton 001_Neutral_0_x_1_0.bvh -o dsg.h5",
       "dg-sample --checkpoint dsg.h5 --audio speech_wavlm.npy --emotion Happy --out speech.bvh"},
      ""};
  const auto args = dg::cli::parse(opts, argc, argv, usage);
  DG_CHECK(args.count("input"), "no .pt file given (see --help)");
  for (const char* k : {"stats", "skeleton", "output"}) DG_CHECK(args.count(k), "missing --", k, " (see --help)");
  dg::DsgImportOptions o;
  o.checkpoint = args["input"].as<std::string>();
  o.stats = args["stats"].as<std::string>();
  o.skeleton = args["skeleton"].as<std::string>();
  o.output = args["output"].as<std::string>();
  o.naming = naming;
  const dg::DsgImportResult r = dg::import_torch_denoiser(o);
  std::printf("%s: %lld parameter tensors (%lld values) and %lld buffers checked; motion %lld, speech %lld, text %lld, "
              "%lld layers -> %s\n",
              o.checkpoint.c_str(), static_cast<long long>(r.tensors), static_cast<long long>(r.parameters),
              static_cast<long long>(r.buffers), static_cast<long long>(r.config.motion_dim),
              static_cast<long long>(r.config.audio_dim), static_cast<long long>(r.config.text_dim),
              static_cast<long long>(r.config.layers), o.output.c_str());
  return 0;
}

dg::cli::Register dsg("dsg", "DiffuseStyleGesture's state_dict (model000450000.pt) -> checkpoint",
                      [](int argc, char** argv) { return run(argc, argv, dg::TorchModelNaming::Dsg, "dsg"); });
dg::cli::Register deepgesture("deepgesture", "an OHGesture (DeepGesture) state_dict -> checkpoint", [](int argc, char** argv) {
  return run(argc, argv, dg::TorchModelNaming::DeepGesture, "deepgesture");
});

}  // namespace
