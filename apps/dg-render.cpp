// dg-render: watch motions. One or more BVH files -> an MP4 (H.264, with the speech as AAC), a
// GIF, one PNG frame or a PNG contact sheet: each skeleton as a shaded figure seen from the
// front and from its right side, on a floor grid, with a frame counter and the time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "data/bvh.hpp"
#include "render/media_info.hpp"
#include "render/movie.hpp"
#include "render/names.hpp"
#include "render/video_writer.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

namespace {
using namespace dg;

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

std::vector<ViewSide> parse_views(const std::string& s) {
  std::vector<ViewSide> views;
  for (const std::string& v : split_list(s)) {
    if (v == "front") views.push_back(ViewSide::Front);
    else if (v == "side") views.push_back(ViewSide::Side);
    else DG_FAIL("--views: unknown view '", v, "' (give front, side or front,side)");
  }
  DG_CHECK(!views.empty(), "--views: give front, side or front,side");
  return views;
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-render", "draw BVH motions as a video (MP4 with speech, GIF) or PNG frames");
  opts.add_options()
    ("bvh", "BVH files (several: side by side, on one clock)", cxxopts::value<std::vector<std::string>>())
    ("o,output", "out.mp4 | out.gif | out.png", cxxopts::value<std::string>())
    ("audio", "speech to mux into the MP4 (wav, flac, ...), cut to the video's length", cxxopts::value<std::string>())
    ("labels", "comma-separated names shown above the figures (default: the file names)", cxxopts::value<std::string>())
    ("views", "front, side or front,side", cxxopts::value<std::string>()->default_value("front,side"))
    ("width", "picture width in pixels (default 1280; GIF 640; a sheet's whole width 1920)", cxxopts::value<int>())
    ("height", "picture height in pixels (default 720; GIF 360; a sheet cell keeps width:height)", cxxopts::value<int>())
    ("fps", "video frame rate (default: the first BVH's; GIF: 25, as GIF delays are in 1/100 s)", cxxopts::value<double>())
    ("start", "video: begin this many seconds into the motion and the speech", cxxopts::value<double>()->default_value("0"))
    ("duration", "video: seconds to render, 0 = to the end", cxxopts::value<double>()->default_value("0"))
    ("frame", "PNG: the frame to draw (default: the middle one)", cxxopts::value<int64_t>())
    ("sheet", "PNG: a contact sheet of N frames spread over the motion", cxxopts::value<int>())
    ("crf", "H.264 quality, 0-51 (lower: better and bigger)", cxxopts::value<int>()->default_value("20"))
    ("preset", "x264 speed preset (ultrafast ... veryslow)", cxxopts::value<std::string>()->default_value("veryfast"));
  cli::add_threads_option(opts);  // the program's and the video encoder's
  opts.parse_positional({"bvh"});
  const auto args = cli::parse(opts, argc, argv,
                               {"A.bvh [B.bvh ...] -o OUT.mp4|OUT.gif|OUT.png [options]",
                                {"dg-render take.bvh --audio take.wav -o take.mp4", "dg-render take.bvh -o take.png --frame 120",
                                 "dg-render real.bvh ours.bvh --labels 'ground truth,ours' --audio speech.wav -o compare.mp4",
                                 "dg-render take.bvh --sheet 12 -o sheet.png"},
                                "The figure's left side is blue, its right side orange; up is +Y (the BVH convention)."});
  DG_CHECK(args.count("bvh"), "give a BVH file: dg-render motion.bvh -o out.mp4 (see --help)");
  DG_CHECK(args.count("output"), "give the output with -o out.mp4|out.gif|out.png");
  const std::vector<std::string> files = args["bvh"].as<std::vector<std::string>>();
  const std::string out = args["output"].as<std::string>();
  const std::string ext = lowercase_extension(out);
  DG_CHECK(ext == ".mp4" || ext == ".gif" || ext == ".png", "-o ", out, ": unknown output extension '", ext,
           "' (use .mp4, .gif or .png)");
  const bool png = ext == ".png", gif = ext == ".gif", sheet = args.count("sheet") > 0;
  DG_CHECK(!sheet || png, "--sheet writes a PNG: give -o sheet.png");
  DG_CHECK(!args.count("frame") || (png && !sheet), "--frame is for a single PNG frame (-o frame.png)");
  DG_CHECK(!args.count("audio") || ext == ".mp4", "--audio goes into an MP4 only (GIF and PNG have no sound)");
  cli::apply_threads_option(args);

  RenderRequest req;
  req.views = parse_views(args["views"].as<std::string>());
  req.width = args.count("width") ? args["width"].as<int>() : sheet ? 1920 : gif ? 640 : 1280;
  req.height = args.count("height") ? args["height"].as<int>() : gif ? 360 : 720;
  DG_CHECK(req.width >= 64 && req.height >= 64 && req.width <= 8192 && req.height <= 8192,
           "--width/--height: give 64..8192 pixels, got ", req.width, "x", req.height);
  DG_CHECK(png || (req.width % 2 == 0 && req.height % 2 == 0), "--width/--height must be even for video, got ",
           req.width, "x", req.height);
  if (gif) req.fps = 25;
  if (args.count("fps")) {
    req.fps = args["fps"].as<double>();
    DG_CHECK(req.fps > 0 && req.fps <= 240, "--fps must be in (0, 240], got ", req.fps);
  }
  req.start = args["start"].as<double>();
  req.duration = args["duration"].as<double>();
  DG_CHECK(req.start >= 0 && std::isfinite(req.start), "--start must be >= 0 seconds, got ", req.start);
  DG_CHECK(req.duration >= 0 && std::isfinite(req.duration), "--duration must be >= 0 seconds, got ", req.duration);
  DG_CHECK(!(png && (req.start > 0 || req.duration > 0)), "--start/--duration are for videos; a PNG takes --frame");
  req.crf = args["crf"].as<int>();
  DG_CHECK(req.crf >= 0 && req.crf <= 51, "--crf must be 0..51, got ", req.crf);
  req.preset = args["preset"].as<std::string>();
  static const std::vector<std::string> presets = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                                   "medium", "slow", "slower", "veryslow"};
  DG_CHECK(std::find(presets.begin(), presets.end(), req.preset) != presets.end(), "--preset '", req.preset,
           "' is not an x264 preset (ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, veryslow)");

  std::vector<std::string> labels;
  if (args.count("labels")) {
    labels = split_list(args["labels"].as<std::string>());
    DG_CHECK(labels.size() == files.size(), "--labels gives ", labels.size(), " names for ", files.size(),
             " BVH files");
  } else {
    for (const std::string& f : files) labels.push_back(std::filesystem::path(f).filename().string());
  }
  std::vector<Figure> figures;
  for (size_t i = 0; i < files.size(); ++i) figures.push_back(figure_from_bvh(read_bvh(files[i]), labels[i]));
  for (const Figure& f : figures) req.figures.push_back(&f);

  Audio audio;
  if (args.count("audio")) {
    audio = read_audio(args["audio"].as<std::string>());
    const double motion = duration_of(req.figures);
    if (std::abs(audio.seconds() - motion) > 1.0)
      std::fprintf(stderr, "dg-render: warning: %s lasts %.2f s but the motion %.2f s\n",
                   args["audio"].as<std::string>().c_str(), audio.seconds(), motion);
    req.audio = &audio;
  }

  if (sheet) {
    render_sheet(out, req, args["sheet"].as<int>());
    std::printf("wrote %s (%d frames)\n", out.c_str(), args["sheet"].as<int>());
  } else if (png) {
    const int64_t frame = args.count("frame") ? args["frame"].as<int64_t>() : figures[0].frames / 2;
    render_png(out, req, frame);
    std::printf("wrote %s (frame %lld of %s)\n", out.c_str(), static_cast<long long>(frame), labels[0].c_str());
  } else {
    const RenderStats st = render_video(out, req);
    std::printf("wrote %s: %lld frames, %.2f s of motion in %.2f s (%.1f frames/s, %.1fx real time; %s)\n",
                out.c_str(), static_cast<long long>(st.frames), st.motion_seconds, st.wall_seconds,
                st.frames / st.wall_seconds, st.motion_seconds / st.wall_seconds, gif ? "gif" : st.encoder.c_str());
    std::fputs(describe(probe_media(out)).c_str(), stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dg::cli::guarded("dg-render", [&] { return run(argc, argv); }); }
