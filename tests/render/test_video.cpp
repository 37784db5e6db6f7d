// Videos read back by demuxing them with FFmpeg's libraries (and with ffprobe when installed):
// the streams, codecs, sizes, frame counts and durations; GIF and the contact sheet.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>

#include "apps/run_program.hpp"
#include "apps/sample_fixture.hpp"
#include "data/audio_io.hpp"
#include "render/media_info.hpp"
#include "render/movie.hpp"
#include "render/scene.hpp"
#include "render_fixture.hpp"

using namespace dg;
namespace fs = std::filesystem;

namespace {

// A 2 s motion at 30 fps waving the left arm.
Figure waving(int frames = 60, double fps = 30) {
  return figure_from_bvh(dgtest::tpose_bvh(frames, fps, [](int k) { return 45 + 40 * std::sin(k * 0.3); }), "wave");
}

bool have_ffprobe() { return std::system("command -v ffprobe >/dev/null 2>&1") == 0; }

std::string capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  if (p) pclose(p);
  return out;
}

}  // namespace

TEST_CASE("video: an MP4 holds H.264 at the motion's rate, one frame per BVH frame, and the speech as AAC", "[render]") {
  const std::string dir = dgtest::scratch_dir("render_mp4");
  const Figure f = waving();
  const std::string wav = dir + "/speech.wav", out = dir + "/wave.mp4";
  dgtest::write_speech(wav, 2.0, 16000);
  const Audio speech = read_audio(wav);
  RenderRequest req;
  req.figures = {&f};
  req.width = 320, req.height = 180;
  req.audio = &speech;
  const RenderStats st = render_video(out, req);
  CHECK(st.frames == 60);
  CHECK(st.motion_seconds == Approx(2.0));
  CHECK(st.encoder.find("264") != std::string::npos);

  const MediaInfo info = probe_media(out);
  CHECK(info.format.find("mp4") != std::string::npos);
  REQUIRE(info.streams.size() == 2);
  const MediaStream* v = info.first("video");
  const MediaStream* a = info.first("audio");
  REQUIRE(v);
  REQUIRE(a);
  CHECK(v->codec == "h264");
  CHECK(v->width == 320);
  CHECK(v->height == 180);
  CHECK(v->fps == Approx(30));
  CHECK(v->packets == 60);
  CHECK(v->seconds == Approx(2.0).margin(1e-6));
  CHECK(a->codec == "aac");
  CHECK(a->sample_rate == 16000);
  CHECK(a->channels == 1);
  CHECK(a->seconds == Approx(2.0).margin(0.07));  // whole 1024-sample AAC frames
  CHECK(info.seconds == Approx(2.0).margin(0.07));
  // Nothing else left in the directory (the temporary file was renamed).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().filename() != "speech.wav";
  CHECK(files == 1);

  if (have_ffprobe()) {
    const std::string dur = capture("ffprobe -v error -show_entries format=duration -of csv=p=0 " + out);
    CHECK(std::stod(dur) == Approx(2.0).margin(0.07));
    const std::string codecs = capture("ffprobe -v error -show_entries stream=codec_name -of csv=p=0 " + out);
    CHECK(codecs == "h264\naac\n");
  } else {
    WARN("ffprobe is not installed: the MP4 was checked with libavformat only");
  }
}

TEST_CASE("video: a decoded MP4 frame shows the drawn frame (colours within H.264's loss)", "[render]") {
  const std::string dir = dgtest::scratch_dir("render_mp4_pixels");
  const Figure f = waving(30);
  RenderRequest req;
  req.figures = {&f};
  req.width = 320, req.height = 192;
  render_video(dir + "/wave.mp4", req);
  // Frame 12 as drawn (the video's frame k is the motion at k / fps).
  Canvas drawn(320, 192);
  const SceneLayout layout = layout_scene({&f}, req.views, Rect{0, 0, 320, 192});
  draw_scene(drawn, layout, {&f}, 12 / 30.0);
  const RgbImage video = decode_video_frame(dir + "/wave.mp4", 12);
  REQUIRE(video.width == 320);
  REQUIRE(video.height == 192);
  // Mean absolute difference per channel, and at a few flat places exactly how far.
  double sum = 0;
  for (int y = 0; y < 192; ++y)
    for (int x = 0; x < 320; ++x)
      for (int c = 0; c < 3; ++c) sum += std::abs(int(video.at(x, y)[c]) - int(drawn.rgb(x, y)[c]));
  const double mean = sum / (320.0 * 192 * 3);
  INFO("mean absolute difference " << mean);
  CHECK(mean < 4);
  for (auto [x, y] : {std::pair{2, 96}, std::pair{100, 60}}) {
    const auto a = video.at(x, y), b = drawn.rgb(x, y);
    for (int c = 0; c < 3; ++c) CHECK(std::abs(int(a[c]) - int(b[c])) <= 6);
  }
  // Frame 0 (the arm elsewhere) is farther from the drawn frame 12 than the decoded frame 12 is.
  const RgbImage other = decode_video_frame(dir + "/wave.mp4", 0);
  double other_sum = 0;
  for (int y = 0; y < 192; ++y)
    for (int x = 0; x < 320; ++x)
      for (int c = 0; c < 3; ++c) other_sum += std::abs(int(other.at(x, y)[c]) - int(drawn.rgb(x, y)[c]));
  CHECK(other_sum > 1.5 * sum);
  CHECK_THROWS_WITH(decode_video_frame(dir + "/wave.mp4", 30), Catch::Contains("past the last (30 frames)"));
}

TEST_CASE("video: longer speech is cut to the motion and --start/--duration take a window of both", "[render]") {
  const std::string dir = dgtest::scratch_dir("render_mp4_cut");
  const Figure f = waving(90);  // 3 s
  dgtest::write_speech(dir + "/long.wav", 5.0, 44100);
  const Audio speech = read_audio(dir + "/long.wav");
  RenderRequest req;
  req.figures = {&f};
  req.width = 160, req.height = 96;
  req.audio = &speech;
  render_video(dir + "/all.mp4", req);
  MediaInfo info = probe_media(dir + "/all.mp4");
  CHECK(info.first("video")->packets == 90);
  CHECK(info.first("audio")->sample_rate == 44100);
  CHECK(info.first("audio")->seconds == Approx(3.0).margin(0.05));
  req.start = 1.0, req.duration = 1.5;
  render_video(dir + "/part.mp4", req);
  info = probe_media(dir + "/part.mp4");
  CHECK(info.first("video")->packets == 45);
  CHECK(info.first("video")->seconds == Approx(1.5).margin(1e-6));
  CHECK(info.first("audio")->seconds == Approx(1.5).margin(0.05));
}

TEST_CASE("video: a GIF at 25 fps of a 30 fps motion, and several motions side by side", "[render]") {
  const std::string dir = dgtest::scratch_dir("render_gif");
  const Figure a = waving(60, 30), b = waving(30, 30);  // b ends after 1 s and holds its last frame
  RenderRequest req;
  req.figures = {&a, &b};
  req.width = 320, req.height = 180;
  req.fps = 25;
  const RenderStats st = render_video(dir + "/two.gif", req);
  CHECK(st.frames == 50);
  const MediaInfo info = probe_media(dir + "/two.gif");
  REQUIRE(info.streams.size() == 1);
  CHECK(info.streams[0].codec == "gif");
  CHECK(info.streams[0].width == 320);
  CHECK(info.streams[0].packets == 50);
  CHECK(info.streams[0].seconds == Approx(2.0).margin(0.02));
}

TEST_CASE("video: a PNG frame and a contact sheet have the sizes asked for", "[render]") {
  const std::string dir = dgtest::scratch_dir("render_png");
  const Figure f = waving();
  RenderRequest req;
  req.figures = {&f};
  req.width = 400, req.height = 240;
  render_png(dir + "/one.png", req, 10);
  MediaInfo info = probe_media(dir + "/one.png");
  REQUIRE(info.streams.size() == 1);
  CHECK(info.streams[0].codec == "png");
  CHECK(info.streams[0].width == 400);
  CHECK(info.streams[0].height == 240);
  // 5 frames: a 3 x 2 grid of 400/3-wide cells keeping 400:240.
  render_sheet(dir + "/sheet.png", req, 5);
  info = probe_media(dir + "/sheet.png");
  CHECK(info.streams[0].width == 400);
  CHECK(info.streams[0].height == 160);
  CHECK_THROWS_WITH(render_png(dir + "/bad.png", req, 60), Catch::Contains("--frame 60") && Catch::Contains("0..59"));
  CHECK(!fs::exists(dir + "/bad.png"));
}
