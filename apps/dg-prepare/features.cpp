// dg-prepare features CLIP.bvh [--fps 20] [--stats STATS] -o OUT.npy|OUT.csv
// One BVH file's 1141-d motion features (layout in docs/features.md), optionally normalised, for inspection and for
// comparison with other implementations.
#include <chrono>
#include <cstdio>
#include <cxxopts.hpp>

#include "cli.hpp"
#include "data/bvh.hpp"
#include "data/csv_matrix.hpp"
#include "data/motion_features.hpp"
#include "data/norm_stats.hpp"
#include "tensor/error.hpp"
#include "tensor/npy.hpp"
#include "tensor/timing.hpp"

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

const dg::cli::Usage kUsage{"CLIP.bvh -o OUT.npy|OUT.csv [options]",
                            {"dg-prepare features take.bvh -o take_features.npy",
                             "dg-prepare features take.bvh --stats data.h5 -o take_normalised.csv"},
                            "The columns are documented in docs/features.md."};

int run(int argc, char** argv) {
  cxxopts::Options opts(argv[0], "one BVH file's motion features: (frames, 16 + 15·joints), float64");
  opts.add_options()
      ("bvh", "input BVH file", cxxopts::value<std::string>())
      ("o,output", "output .npy or .csv", cxxopts::value<std::string>())
      ("fps", "output frame rate; 0 = the file's own. A source rate that is not a whole multiple is resampled "
              "(slerp) unless --no-resample", cxxopts::value<double>()->default_value("20"))
      ("no-resample", "reject source rates that are not a whole multiple of --fps")
      ("stats", "normalise with these statistics: a directory with mean.csv/std.csv (or dsg_*), or FILE.h5[:/group]",
       cxxopts::value<std::string>())
      ("ground-joint", "root_pos is this joint's ground projection", cxxopts::value<std::string>()->default_value("Spine2"))
      ("head-joint", "the gaze comes from this joint", cxxopts::value<std::string>()->default_value("Head"))
      ("f32", "write float32 .npy instead of float64");
  opts.parse_positional({"bvh"});
  const auto args = dg::cli::parse(opts, argc, argv, kUsage);
  DG_USAGE_CHECK(args.count("bvh"), "give the BVH file: dg-prepare features CLIP.bvh -o OUT.npy");
  DG_USAGE_CHECK(args.count("output"), "give the output file with -o OUT.npy or -o OUT.csv");
  const std::string out = args["output"].as<std::string>();
  DG_USAGE_CHECK(ends_with(out, ".npy") || ends_with(out, ".csv"), "the output '", out, "' must end in .npy or .csv");
  DG_USAGE_CHECK(args["fps"].as<double>() >= 0 && args["fps"].as<double>() <= 1000,
                 "--fps must be in [0, 1000] (0 = the file's own rate), got ", args["fps"].as<double>());

  const auto start = std::chrono::steady_clock::now();
  const dg::Bvh bvh = dg::read_bvh(args["bvh"].as<std::string>());
  dg::MotionFeatureOptions options;
  options.fps = args["fps"].as<double>();
  if (args.count("no-resample")) options.mismatch = dg::RateMismatch::Reject;
  options.ground_joint = args["ground-joint"].as<std::string>();
  options.head_joint = args["head-joint"].as<std::string>();
  const dg::RatePlan plan = dg::plan_frame_rate(bvh.frame_time, options, bvh.source);
  dg::MotionFeatures f = dg::extract_motion_features(bvh, options);
  if (args.count("stats")) {
    const std::string stats_file = args["stats"].as<std::string>();
    const dg::NormStats stats = dg::load_norm_stats(stats_file);
    DG_CHECK(stats.dim() == f.dim, "--stats ", stats.source, ": the statistics have ", stats.dim(),
             " dimensions; the features of ", bvh.source, " have ", f.dim);
    stats.normalize(f.values);
  }
  if (ends_with(out, ".csv"))
    dg::write_csv_matrix(out, f.frames, f.dim, f.values);
  else
    dg::write_npy(out, dg::Shape({f.frames, f.dim}), f.values, !args.count("f32"));
  const double secs = dg::seconds_since(start);
  const char* how = plan.kind == dg::RatePlan::Native ? "native rate"
                    : plan.kind == dg::RatePlan::Decimate ? "decimated"
                                                          : "resampled (slerp)";
  std::printf("%s: %lld frames at %g fps (source %g fps, %s) x %d features%s -> %s in %.2f s\n", bvh.source.c_str(),
              static_cast<long long>(f.frames), f.fps, bvh.fps(), how, f.dim,
              args.count("stats") ? ", normalised" : "", out.c_str(), secs);
  return 0;
}

dg::cli::Register reg("features", "one BVH file's 1141-d motion features (.npy or .csv)", run);

}  // namespace
