// dg-bench motion [--bvh PATH] [--repeat N]
// Throughput of the motion side of dg-prepare on a real take: parsing the BVH, and extracting the
// 1141-d features at the file's own rate and at 20 fps. Prints frames/s and hours of mocap per
// minute of compute.
#include <chrono>
#include <cstdio>
#include <cxxopts.hpp>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "data/bvh.hpp"
#include "data/motion_features.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <class Fn>
double best_seconds(int repeat, Fn&& fn) {
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    fn();
    best = std::min(best, dg::seconds_since(t0));
  }
  return best;
}

void report(const char* what, int64_t source_frames, double source_fps, double secs) {
  const double mocap_hours = source_frames / source_fps / 3600.0;
  std::printf("  %-34s %8.1f ms  %10.0f source frames/s  %7.1f hours of mocap per minute\n", what, secs * 1e3,
              source_frames / secs, mocap_hours / secs * 60.0);
}

int run(int argc, char** argv) {
  cxxopts::Options opts(argv[0], "time BVH parsing and motion-feature extraction on a real take");
  opts.add_options()
      ("bvh", "the take", cxxopts::value<std::string>()->default_value("../shared/fixtures/zeggs_take/067_Speech_2_x_1_0.bvh"))
      ("repeat", "repetitions (the best is reported)", cxxopts::value<int>()->default_value("5"));
  const auto args = dg::cli::parse(opts, argc, argv, {"[options]", {"dg-bench motion --bvh take.bvh --repeat 5"}, ""});
  const std::string path = args["bvh"].as<std::string>();
  const int repeat = std::max(1, args["repeat"].as<int>());
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open '", path, "' (give the take with --bvh)");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();

  dg::Bvh bvh;
  const double parse = best_seconds(repeat, [&] { bvh = dg::parse_bvh(text, path); });
  std::printf("%s: %lld frames at %g fps (%.1f s), %d joints, %d threads\n", path.c_str(),
              static_cast<long long>(bvh.frames), bvh.fps(), bvh.frames / bvh.fps(),
              static_cast<int>(bvh.joints.size()), dg::num_threads());
  report("parse BVH text", bvh.frames, bvh.fps(), parse);
  dg::MotionFeatureOptions native;
  native.fps = 0;
  dg::MotionFeatures f;
  const double at_native = best_seconds(repeat, [&] { f = dg::extract_motion_features(bvh, native); });
  report("features at the native rate", bvh.frames, bvh.fps(), at_native);
  const double at_20 = best_seconds(repeat, [&] { f = dg::extract_motion_features(bvh, 20.0); });
  report("features at 20 fps", bvh.frames, bvh.fps(), at_20);
  report("parse + features at the native rate", bvh.frames, bvh.fps(), parse + at_native);
  // An hour of 60 fps mocap: 216,000 lines to parse and, at 20 fps, 72,000 frames to convert
  // (decimation happens before conversion), at this take's per-frame costs.
  const double hour = 216000.0 * parse / bvh.frames + 72000.0 * at_native / bvh.frames;
  std::printf("  estimate for an hour of 60 fps mocap to 20 fps features: %.1f s (%.0f hours per minute)\n", hour,
              60.0 / hour);
  return 0;
}

dg::cli::Register reg("motion", "BVH parsing and 1141-d motion-feature extraction throughput", run);

}  // namespace
