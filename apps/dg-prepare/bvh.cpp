// dg-prepare bvh FEATURES.npy [--smooth] [--upsample repeat|linear|slerp] -o OUT.bvh
// Motion features back to a BVH file (SPEC §6) on the ZeroEGGS layout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>

#include "cli.hpp"
#include "data/bvh.hpp"
#include "data/csv_matrix.hpp"
#include "data/motion_inverse.hpp"
#include "data/norm_stats.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

dg::MotionFeatures read_features(const std::string& path, double fps) {
  dg::MotionFeatures f;
  if (ends_with(path, ".csv")) {
    dg::CsvMatrix m = dg::read_csv_matrix(path);
    f.frames = m.rows;
    f.dim = static_cast<int>(m.cols);
    f.values = std::move(m.values);
  } else {
    dg::NpyArray a = dg::read_npy(path);
    DG_CHECK(a.shape.ndim() == 2, path, ": expected a (frames, features) array, found shape ", a.shape.str());
    f.frames = a.shape[0];
    f.dim = static_cast<int>(a.shape[1]);
    f.values = std::move(a.values);
  }
  for (size_t i = 0; i < f.values.size(); ++i)
    DG_CHECK(std::isfinite(f.values[i]), path, ": value ", f.values[i], " at frame ", i / std::max(f.dim, 1),
             ", feature ", i % std::max(f.dim, 1), " is not finite");
  f.fps = fps;
  f.dt = 1.0 / fps;
  return f;
}

// A BVH file (its hierarchy and offsets) or FILE.h5[:/group] (default group /skeleton).
dg::Skeleton read_skeleton_from(const std::string& spec) {
  if (ends_with(spec, ".bvh")) return dg::read_bvh(spec).skeleton();
  std::string file = spec, group = "/skeleton";
  const size_t colon = spec.rfind(":/");
  if (colon != std::string::npos) file = spec.substr(0, colon), group = spec.substr(colon + 1);
  DG_CHECK(std::filesystem::exists(file), "the skeleton '", spec, "' does not exist");
  dg::H5File h5(file, dg::H5File::Mode::Read);
  return dg::read_skeleton(h5, group);
}

int run(int argc, char** argv) {
  cxxopts::Options opts(argv[0], "motion features (.npy or .csv, frames × 1141) to a BVH file");
  opts.positional_help("FEATURES.npy");
  opts.add_options()
      ("features", "input features", cxxopts::value<std::string>())
      ("o,output", "output .bvh", cxxopts::value<std::string>())
      ("fps", "frame rate of the features", cxxopts::value<double>()->default_value("20"))
      ("factor", "output frames per feature frame", cxxopts::value<int>()->default_value("3"))
      ("smooth", "Savitzky–Golay (15, 2) over every feature channel first")
      ("upsample", "repeat (the reference), linear or slerp", cxxopts::value<std::string>()->default_value("repeat"))
      ("stats", "the features are normalised: denormalise with these statistics (directory or FILE.h5[:/group])",
       cxxopts::value<std::string>())
      ("skeleton", "offsets and hierarchy from a BVH file or FILE.h5[:/group]; default: the ZeroEGGS hierarchy "
                   "with offsets from frame 0 of the features", cxxopts::value<std::string>())
      ("reference", "reproduce DSG exactly: raw root quaternion, offsets from frame 0")
      ("h,help", "show this help");
  opts.parse_positional({"features"});
  const auto args = opts.parse(argc, argv);
  if (args.count("help") || !args.count("features")) {
    std::printf("%s\n", opts.help().c_str());
    return args.count("help") ? 0 : 2;
  }
  DG_CHECK(args.count("output"), "give the output file with -o OUT.bvh");
  const std::string in = args["features"].as<std::string>(), out = args["output"].as<std::string>();

  dg::MotionFeatures f = read_features(in, args["fps"].as<double>());
  if (args.count("stats")) {
    const std::string stats_file = args["stats"].as<std::string>();
    const dg::NormStats stats = dg::load_norm_stats(stats_file);
    DG_CHECK(stats.dim() == f.dim, "--stats ", stats_file, ": the statistics have ", stats.dim(), " dimensions; ", in,
             " has ", f.dim);
    stats.denormalize(f.values);
  }
  dg::InverseOptions options = args.count("reference") ? dg::InverseOptions::reference(false) : dg::InverseOptions{};
  options.smooth = args.count("smooth") > 0;
  options.upsample = dg::parse_upsample(args["upsample"].as<std::string>());
  options.upsample_factor = args["factor"].as<int>();
  dg::Skeleton skeleton;
  if (args.count("skeleton")) {
    skeleton = read_skeleton_from(args["skeleton"].as<std::string>());
  } else {
    DG_CHECK(f.dim == dg::kZeggsMotionDim, in, " has ", f.dim, " features per frame; without --skeleton only the ",
             dg::kZeggsMotionDim, "-d ZeroEGGS layout is known");
    skeleton = dg::zeggs_skeleton();
    options.offsets = dg::InverseOptions::Offsets::FirstFrame;
  }
  const dg::Bvh bvh = dg::features_to_bvh(f, skeleton, options);
  dg::write_bvh(out, bvh);
  std::printf("%s: %lld frames x %d features at %g fps -> %s: %lld frames at %g fps%s\n", in.c_str(),
              static_cast<long long>(f.frames), f.dim, f.fps, out.c_str(), static_cast<long long>(bvh.frames),
              1.0 / bvh.frame_time, options.smooth ? " (smoothed)" : "");
  return 0;
}

dg::cli::Register reg("bvh", "motion features back to a BVH file on the ZeroEGGS layout", run);

}  // namespace
