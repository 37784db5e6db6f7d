// dg-bench render [--bvh PATH] [--audio WAV] [--seconds S] [--width W --height H]
// How fast dg-render turns a motion into an MP4 (H.264 + AAC): frames per second and real-time
// factor (seconds of motion per second of wall time; > 1 is faster than real time), with the
// CPU time split into drawing (Cairo, this thread) and the rest (colour conversion, libx264's
// threads, AAC, muxing). There is no reference to compare with: the usual way to watch a BVH is
// Blender, which renders through a GPU and a scene graph.
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>
#include <unistd.h>

#include "cli.hpp"
#include "data/audio_io.hpp"
#include "data/bvh.hpp"
#include "render/figure.hpp"
#include "render/movie.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

namespace {
using namespace dg;

int run(int argc, char** argv) {
  cxxopts::Options opts(argv[0], "dg-render's speed: BVH (+ speech) -> H.264/AAC MP4");
  opts.add_options()
      ("bvh", "the motion", cxxopts::value<std::string>()->default_value("../shared/fixtures/zeggs_take/067_Speech_2_x_1_0.bvh"))
      ("audio", "its speech (default: the BVH's name with .wav, when it exists)", cxxopts::value<std::string>())
      ("seconds", "seconds of motion to render (0 = all)", cxxopts::value<double>()->default_value("20"))
      ("width", "pixels", cxxopts::value<int>()->default_value("1280"))
      ("height", "pixels", cxxopts::value<int>()->default_value("720"));
  cli::add_threads_option(opts, "", "2");  // the program's and the video encoder's
  const auto args = cli::parse(opts, argc, argv, {"[options]", {"dg-bench render --seconds 20 --threads 2"}, ""});
  cli::apply_threads_option(args);
  const std::string path = args["bvh"].as<std::string>();
  DG_CHECK(std::filesystem::exists(path), "cannot open '", path, "' (give the motion with --bvh)");
  const Figure figure = figure_from_bvh(read_bvh(path), std::filesystem::path(path).filename().string());
  std::string wav = args.count("audio") ? args["audio"].as<std::string>() : "";
  if (wav.empty() && std::filesystem::exists(std::filesystem::path(path).replace_extension(".wav")))
    wav = std::filesystem::path(path).replace_extension(".wav").string();
  Audio audio;
  if (!wav.empty()) audio = read_audio(wav);

  RenderRequest req;
  req.figures = {&figure};
  req.width = args["width"].as<int>();
  req.height = args["height"].as<int>();
  req.duration = args["seconds"].as<double>();
  req.audio = wav.empty() ? nullptr : &audio;
  const std::string out = (std::filesystem::temp_directory_path() / ("dg-bench-render-" + std::to_string(getpid()) + ".mp4")).string();
  const RenderStats st = render_video(out, req);
  const double wall = st.wall_seconds;
  std::filesystem::remove(out);

  std::printf("%s: %lld frames at %g fps, %dx%d, %s, %d threads%s\n", path.c_str(), static_cast<long long>(st.frames),
              figure.fps, req.width, req.height, st.encoder.c_str(), num_threads(), wav.empty() ? "" : ", with speech");
  std::printf("  %.2f s of motion in %.2f s wall: %.1f frames/s, %.2fx real time\n", st.motion_seconds, wall,
              st.frames / wall, st.motion_seconds / wall);
  std::printf("  CPU per frame: %.2f ms drawing + %.2f ms converting/encoding/muxing = %.2f ms (all threads)\n",
              1e3 * st.draw_cpu_seconds / st.frames, 1e3 * (st.cpu_seconds - st.draw_cpu_seconds) / st.frames,
              1e3 * st.cpu_seconds / st.frames);
  std::printf("fps=%.2f\nrealtime_factor=%.3f\ndraw_cpu_ms_per_frame=%.3f\ncpu_ms_per_frame=%.3f\n"
              "cpu_realtime_factor=%.3f\n",
              st.frames / wall, st.motion_seconds / wall, 1e3 * st.draw_cpu_seconds / st.frames,
              1e3 * st.cpu_seconds / st.frames, st.motion_seconds / st.cpu_seconds);
  return 0;
}

dg::cli::Register reg("render", "dg-render's speed: frames/s and real-time factor of BVH -> MP4", run);
}  // namespace
