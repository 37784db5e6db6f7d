// dg-render as a program: what it writes and prints, and bad input: a clear message, a non-zero
// exit and no output file (nor a temporary one) left behind.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "apps/run_program.hpp"
#include "apps/sample_fixture.hpp"
#include "render/media_info.hpp"
#include "render_fixture.hpp"

namespace fs = std::filesystem;

namespace {

struct Setup {
  std::string dir, bvh, wav;
  explicit Setup(const std::string& name) : dir(dgtest::scratch_dir(name)), bvh(dir + "/wave.bvh"), wav(dir + "/speech.wav") {
    std::ofstream(bvh) << dgtest::tpose_bvh_text(30, 30, [](int k) { return 3.0 * k; });
    dgtest::write_speech(wav, 1.0);
  }
  std::string path(const std::string& f) const { return dir + "/" + f; }
  // Everything in the directory besides the inputs.
  std::vector<std::string> outputs() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path() != bvh && e.path() != wav) out.push_back(e.path().filename().string());
    return out;
  }
};

}  // namespace

TEST_CASE("dg-render: an MP4 with speech, reported with its streams", "[dg-render]") {
  const Setup s("dg_render_mp4");
  const auto r = dgtest::run_program("dg-render", s.bvh + " --audio " + s.wav + " -o " + s.path("out.mp4") +
                                                      " --width 320 --height 180 --threads 2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("30 frames") != std::string::npos);
  CHECK(r.output.find("video h264 320x180 30 fps, 30 frames") != std::string::npos);
  CHECK(r.output.find("audio aac 16000 Hz") != std::string::npos);
  const dg::MediaInfo info = dg::probe_media(s.path("out.mp4"));
  CHECK(info.first("video")->packets == 30);
  CHECK(s.outputs() == std::vector<std::string>{"out.mp4"});
}

TEST_CASE("dg-render: PNG frame, contact sheet and a side-by-side comparison", "[dg-render]") {
  const Setup s("dg_render_png");
  auto r = dgtest::run_program("dg-render", s.bvh + " --frame 5 -o " + s.path("f.png") + " --width 320 --height 200");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(dg::probe_media(s.path("f.png")).streams.at(0).width == 320);
  r = dgtest::run_program("dg-render", s.bvh + " --sheet 4 -o " + s.path("sheet.png") + " --width 400 --height 200");
  CHECK(r.exit_code == 0);
  CHECK(dg::probe_media(s.path("sheet.png")).streams.at(0).height == 200);  // 2 x 2 cells of 200 x 100
  r = dgtest::run_program("dg-render", s.bvh + " " + s.bvh + " --labels real,generated --views front -o " +
                                           s.path("cmp.gif") + " --width 320 --height 180");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(dg::probe_media(s.path("cmp.gif")).streams.at(0).packets == 25);  // 1 s at GIF's 25 fps
}

TEST_CASE("dg-render: bad input gives a clear error, exit 1 and no output", "[dg-render]") {
  const Setup s("dg_render_errors");
  std::ofstream(s.path("broken.bvh")) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n";
  std::ofstream(s.path("noise.wav")) << "this is not a sound file";
  fs::create_directories(s.path("taken.mp4"));  // a directory where the output should go
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {s.path("missing.bvh") + " -o " + s.path("o.mp4"), "missing.bvh"},
      {s.path("broken.bvh") + " -o " + s.path("o.mp4"), "broken.bvh:5"},
      {s.bvh + " --audio " + s.path("noise.wav") + " -o " + s.path("o.mp4"), "noise.wav"},
      {s.bvh + " --audio " + s.path("absent.wav") + " -o " + s.path("o.mp4"), "absent.wav"},
      {s.bvh + " -o " + s.path("o.avi"), "unknown output extension '.avi'"},
      {s.bvh + " -o " + s.path("no/such/dir/o.mp4"), "does not exist"},
      {s.bvh + " -o " + s.path("taken.mp4"), "taken.mp4"},
      {s.bvh + " --labels a,b -o " + s.path("o.mp4"), "--labels gives 2 names for 1 BVH files"},
      {s.bvh + " --views top -o " + s.path("o.png"), "unknown view 'top'"},
      {s.bvh + " --frame 30 -o " + s.path("o.png"), "--frame 30 is outside"},
      {s.bvh + " --width 321 -o " + s.path("o.mp4"), "even"},
      {s.bvh + " --audio " + s.wav + " -o " + s.path("o.gif"), "MP4 only"},
      {s.bvh + " --start 5 -o " + s.path("o.mp4"), "--start 5"},
      {s.bvh + " --preset quick -o " + s.path("o.mp4"), "--preset 'quick'"},
      {s.bvh + " --crf 60 -o " + s.path("o.mp4"), "--crf must be 0..51"},
      {"-o " + s.path("o.mp4"), "give a BVH file"},
      {s.bvh, "-o out.mp4"},
  };
  for (const Case& c : cases) {
    const auto r = dgtest::run_program("dg-render", c.args);
    INFO("dg-render " << c.args << "\n" << r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK(r.output.find("dg-render: error:") != std::string::npos);
  }
  // Only the inputs and the directory in the way remain: no output, no temporary file.
  std::vector<std::string> left = s.outputs();
  std::sort(left.begin(), left.end());
  CHECK(left == std::vector<std::string>{"broken.bvh", "noise.wav", "taken.mp4"});
  CHECK(fs::is_directory(s.path("taken.mp4")));
}

TEST_CASE("dg-render: --help shows examples", "[dg-render]") {
  const auto r = dgtest::run_program("dg-render", "--help");
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("dg-render take.bvh --audio take.wav -o take.mp4") != std::string::npos);
}
