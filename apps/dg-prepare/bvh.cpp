// dg-prepare bvh FEATURES.npy [--stats CK.h5] [--smooth] [--upsample slerp|linear|repeat] -o OUT.bvh
// Motion features back to a BVH file on the ZeroEGGS layout. Normalised features (the model's
// output, as dg-sample --features-out writes them) are recognised and need --stats.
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

// Raw features hold the root rotation as a unit quaternion (channels 3-6) in every frame;
// normalised ones ((x - mean) / std) almost never do.
bool looks_normalised(const dg::MotionFeatures& f) {
  if (f.dim < dg::MotionLayout::root_vel || f.frames == 0) return false;
  int64_t unit = 0;
  for (int64_t t = 0; t < f.frames; ++t) {
    double n2 = 0;
    for (int c = dg::MotionLayout::root_rot; c < dg::MotionLayout::root_vel; ++c) n2 += f.at(t, c) * f.at(t, c);
    unit += std::abs(std::sqrt(n2) - 1) < 1e-3;
  }
  return unit < f.frames * 9 / 10;
}

const dg::cli::Usage kUsage{
    "FEATURES.npy|.csv -o OUT.bvh [options]",
    {"dg-prepare bvh clip_features.npy -o clip.bvh",
     "dg-prepare bvh sampled.npy --stats runs/quickstart/ckpt-00001000.h5 --smooth -o sampled.bvh"},
    "Raw features (dg-prepare features) decode as they are. Normalised features (dg-sample --features-out,\n"
    "dg-prepare features --stats) are recognised by their root rotation, which is a unit quaternion only in raw\n"
    "features, and need the statistics they were normalised with: --stats CK.h5 (a checkpoint or a dataset:\n"
    "its /stats/motion group), FILE.h5:/group, or a folder with mean.csv and std.csv. --assume overrides the\n"
    "recognition."};

int run(int argc, char** argv) {
  cxxopts::Options opts(argv[0], "motion features (.npy or .csv, frames × 1141) to a BVH file");
  opts.add_options()
      ("features", "input features", cxxopts::value<std::string>())
      ("o,output", "output .bvh", cxxopts::value<std::string>(), "OUT.bvh")
      ("fps", "frame rate of the features", cxxopts::value<double>()->default_value("20"))
      ("factor", "output frames per feature frame", cxxopts::value<int>()->default_value("3"))
      ("smooth", "Savitzky–Golay (15, 2) over every feature channel first")
      ("upsample", "slerp | linear | repeat (the reference: each pose held --factor frames)",
       cxxopts::value<std::string>()->default_value("slerp"))
      ("stats", "the statistics of normalised features: CK.h5 (checkpoint or dataset), FILE.h5:/group or a folder "
                "with mean.csv/std.csv", cxxopts::value<std::string>(), "STATS")
      ("assume", "raw | normalised: skip recognising which the features are", cxxopts::value<std::string>(), "KIND")
      ("skeleton", "offsets and hierarchy from a BVH file or FILE.h5[:/group]; default: the ZeroEGGS hierarchy "
                   "with offsets from frame 0 of the features", cxxopts::value<std::string>(), "SKELETON")
      ("reference", "reproduce DSG exactly: raw root quaternion, offsets from frame 0");
  opts.parse_positional({"features"});
  const auto args = dg::cli::parse(opts, argc, argv, kUsage);
  DG_USAGE_CHECK(args.count("features"), "give the features: dg-prepare bvh FEATURES.npy -o OUT.bvh");
  DG_USAGE_CHECK(args.count("output"), "give the output file with -o OUT.bvh");
  const std::string in = args["features"].as<std::string>(), out = args["output"].as<std::string>();
  DG_USAGE_CHECK(ends_with(out, ".bvh"), "the output '", out, "' must end in .bvh");
  const double fps = args["fps"].as<double>();
  DG_USAGE_CHECK(std::isfinite(fps) && fps > 0 && fps <= 1000, "--fps must be in (0, 1000], got ", fps);
  const int factor = args["factor"].as<int>();
  DG_USAGE_CHECK(factor >= 1 && factor <= 100, "--factor must be in [1, 100], got ", factor);
  const std::string upsample = args["upsample"].as<std::string>();
  DG_USAGE_CHECK(upsample == "slerp" || upsample == "linear" || upsample == "repeat",
                 "--upsample must be slerp, linear or repeat, got '", upsample, "'");
  std::string assume = args.count("assume") ? args["assume"].as<std::string>() : "";
  DG_USAGE_CHECK(assume.empty() || assume == "raw" || assume == "normalised", "--assume must be raw or normalised, got '",
                 assume, "'");

  dg::MotionFeatures f = read_features(in, fps);
  const bool normalised = assume.empty() ? looks_normalised(f) : assume == "normalised";
  if (normalised) {
    DG_CHECK(args.count("stats"), in, " holds normalised features (its root rotation is not a unit quaternion: the "
             "model's output, as dg-sample --features-out writes it); give the statistics they were normalised with, "
             "--stats CK.h5 (the checkpoint), or --assume raw if they are raw");
    const std::string stats_file = args["stats"].as<std::string>();
    const dg::NormStats stats = dg::load_norm_stats(stats_file);
    DG_CHECK(stats.dim() == f.dim, "--stats ", stats.source, ": the statistics have ", stats.dim(), " dimensions; ", in,
             " has ", f.dim);
    stats.denormalize(f.values);
  } else {
    DG_CHECK(!args.count("stats"), in, " holds raw features (its root rotation is a unit quaternion in every frame); "
             "--stats would denormalise them a second time. Drop --stats, or --assume normalised if they are");
  }
  dg::InverseOptions options = args.count("reference") ? dg::InverseOptions::reference(false) : dg::InverseOptions{};
  options.smooth = args.count("smooth") > 0;
  options.upsample = dg::parse_upsample(upsample);
  options.upsample_factor = factor;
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
  std::printf("%s: %lld frames x %d %s features at %g fps -> %s: %lld frames at %g fps%s\n", in.c_str(),
              static_cast<long long>(f.frames), f.dim, normalised ? "normalised" : "raw", f.fps, out.c_str(),
              static_cast<long long>(bvh.frames), 1.0 / bvh.frame_time, options.smooth ? " (smoothed)" : "");
  return 0;
}

dg::cli::Register reg("bvh", "motion features back to a BVH file on the ZeroEGGS layout", run);

}  // namespace
