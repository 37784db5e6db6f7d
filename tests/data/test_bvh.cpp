// The BVH reader on what real files contain, its errors (each with file and line), and the
// ZeroEGGS-layout writer.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "data/bvh.hpp"
#include "data/motion.hpp"
#include "tensor/error.hpp"

using namespace dg;

namespace {

// Two joints and an End Site; the root has 6 channels in ZeroEGGS order, the child 3.
const char* kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 90 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT Spine\n"
    "\t{\n"
    "\t\tOFFSET 0 10 0\n"
    "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 5 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.016667\n"
    "1 90 2 0 0 0 0 0 0\n"
    "3 91 4 90 0 0 0 45 0\n";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

// Parses `text` and returns the error message (failing the test when there is none).
std::string error_of(const std::string& text) {
  try {
    parse_bvh(text, "clip.bvh");
  } catch (const Error& e) {
    return e.what();
  }
  FAIL("no error for:\n" << text);
  return "";
}

}  // namespace

TEST_CASE("BVH: a small file parses into joints, channels, End Sites and motion") {
  const Bvh b = parse_bvh(kSmall, "small.bvh");
  REQUIRE(b.joints.size() == 2);
  CHECK(b.joints[0].name == "Hips");
  CHECK(b.joints[1].parent == 0);
  CHECK(b.joints[1].offset == Vec3(0, 10, 0));
  CHECK(b.joints[1].first_channel == 6);
  REQUIRE(b.joints[1].end_site.has_value());
  CHECK(*b.joints[1].end_site == Vec3(0, 5, 0));
  CHECK_FALSE(b.joints[0].end_site.has_value());
  CHECK(b.channels == 9);
  CHECK(b.frames == 2);
  CHECK(b.frame_time == 0.016667);
  CHECK(b.row(1)[3] == 90);
  CHECK(b.row(1)[7] == 45);
  // Positions replace the root's OFFSET; rotations compose in channel order.
  const Motion m = motion_from_bvh(b);
  CHECK(m.pos(1, 0) == Vec3(3, 91, 4));
  CHECK(m.pos(1, 1) == Vec3(0, 10, 0));
  const Quat rz = axis_quat(Axis::Z, M_PI / 2);
  CHECK(std::abs(dot(m.rot(1, 0), rz)) == Approx(1.0));
}

TEST_CASE("BVH: CRLF, tabs, odd spacing, channel orders and a root without positions") {
  std::string text = replace(kSmall, "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation",
                             "CHANNELS 3 Xrotation Zrotation Yrotation");
  text = replace(text, "1 90 2 0 0 0 0 0 0", "  10\t0   0 0 0 0  ");
  text = replace(text, "3 91 4 90 0 0 0 45 0", "0 0 20 0 45 0");
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const Bvh b = parse_bvh(crlf + "\r\n\r\n", "crlf.bvh");
  CHECK(b.channels == 6);
  const Motion m = motion_from_bvh(b);
  CHECK(m.pos(0, 0) == Vec3(0, 90, 0));  // no position channels: the OFFSET
  // X then Z then Y, each in degrees: q = q_x(10°) ⊗ q_z(0) ⊗ q_y(0).
  CHECK(std::abs(dot(m.rot(0, 0), axis_quat(Axis::X, 10 * M_PI / 180))) == Approx(1.0));
  const Quat want = axis_quat(Axis::X, 0) * axis_quat(Axis::Z, 0) * axis_quat(Axis::Y, 20 * M_PI / 180);
  CHECK(std::abs(dot(m.rot(1, 0), want)) == Approx(1.0));
  // Positions in any order and only some axes; "Frames:N" without a space; a UTF-8 BOM; "+1".
  std::string mixed = replace(kSmall, "CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 4 Yposition Xrotation Yrotation Zrotation");
  mixed = replace(mixed, "Frames: 2", "Frames:2");
  mixed = replace(mixed, "1 90 2 0 0 0 0 0 0", "1 90 2 0 0 0 +12 0 0 0");
  mixed = replace(mixed, "3 91 4 90 0 0 0 45 0", "3 91 4 90 0 0 7 0 0 0");
  const Bvh c = parse_bvh("\xEF\xBB\xBF" + mixed, "mixed.bvh");
  const Motion mc = motion_from_bvh(c);
  CHECK(mc.pos(0, 1) == Vec3(0, 12, 0));
  CHECK(mc.pos(1, 1) == Vec3(0, 7, 0));
}

TEST_CASE("BVH: malformed input is an error naming the file and the line") {
  using Catch::Contains;
  const std::string s = kSmall;
  // Bad tokens.
  CHECK_THAT(error_of(replace(s, "OFFSET 0 10 0", "OFFSET 0 x1 0")), Contains("clip.bvh:8:") && Contains("'x1'"));
  CHECK_THAT(error_of(replace(s, "HIERARCHY", "HIERARCHIE")), Contains("clip.bvh:1:") && Contains("HIERARCHY"));
  CHECK_THAT(error_of(replace(s, "\tJOINT Spine", "\tJIONT Spine")), Contains("clip.bvh:6:") && Contains("JIONT"));
  CHECK_THAT(error_of(replace(s, "3 91 4 90 0 0 0 45 0", "3 91 4 90 0 0 0 4,5 0")),
             Contains("clip.bvh:20:") && Contains("'4,5' is not a number"));
  CHECK_THAT(error_of(replace(s, "Zrotation Yrotation Xrotation\n\t\tEnd", "Zrotation Yrotation Wrotation\n\t\tEnd")),
             Contains("clip.bvh:9:") && Contains("Wrotation"));
  // Channel counts that disagree with the names.
  CHECK_THAT(error_of(replace(s, "CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation")),
             Contains("clip.bvh:10:") && Contains("CHANNELS 4 lists 3 channel names"));
  CHECK_THAT(error_of(replace(s, "CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 2 Zrotation Yrotation Xrotation")),
             Contains("clip.bvh:9:") && Contains("'Xrotation'"));
  CHECK_THAT(error_of(replace(s, "CHANNELS 3 Zrotation", "CHANNELS 7 Zrotation")), Contains("clip.bvh:9:") && Contains("0 to 6"));
  CHECK_THAT(error_of(replace(s, "CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 3 Zrotation Zrotation Xrotation")),
             Contains("clip.bvh:9:") && Contains("twice"));
  // Motion rows with the wrong number of values.
  CHECK_THAT(error_of(replace(s, "3 91 4 90 0 0 0 45 0", "3 91 4 90 0 0 0 45")),
             Contains("clip.bvh:20:") && Contains("8 values") && Contains("9 channels"));
  CHECK_THAT(error_of(replace(s, "1 90 2 0 0 0 0 0 0", "1 90 2 0 0 0 0 0 0 0")), Contains("clip.bvh:19:") && Contains("10 values"));
  // Truncated and over-long motion.
  CHECK_THAT(error_of(replace(s, "Frames: 2", "Frames: 3")), Contains("clip.bvh:20:") && Contains("truncated"));
  CHECK_THAT(error_of(replace(s, "Frames: 2", "Frames: 1000000000000")), Contains("clip.bvh:20:") && Contains("truncated"));
  CHECK_THAT(error_of(s.substr(0, s.find("1 90 2"))), Contains("clip.bvh:18:") && Contains("only 0 motion lines"));
  CHECK_THAT(error_of(s + "5 5 5 0 0 0 0 0 0\n"), Contains("clip.bvh:21:") && Contains("more motion lines"));
  CHECK_THAT(error_of(s.substr(0, s.find("MOTION"))), Contains("unexpected end of file"));
  CHECK_THAT(error_of(s.substr(0, s.find("\t}\n}"))), Contains("unexpected end of file"));
  // NaN and infinity.
  CHECK_THAT(error_of(replace(s, "0 45 0", "0 nan 0")), Contains("clip.bvh:20:") && Contains("not finite"));
  CHECK_THAT(error_of(replace(s, "1 90 2", "1 inf 2")), Contains("clip.bvh:19:") && Contains("not finite"));
  CHECK_THAT(error_of(replace(s, "OFFSET 0 90 0", "OFFSET 0 NaN 0")), Contains("clip.bvh:4:") && Contains("not finite"));
  // Frame time <= 0, bad frame counts.
  CHECK_THAT(error_of(replace(s, "Frame Time: 0.016667", "Frame Time: 0")), Contains("clip.bvh:18:") && Contains("positive"));
  CHECK_THAT(error_of(replace(s, "Frame Time: 0.016667", "Frame Time: -0.01")), Contains("clip.bvh:18:") && Contains("positive"));
  CHECK_THAT(error_of(replace(s, "Frames: 2", "Frames: -2")), Contains("clip.bvh:17:") && Contains("negative"));
  CHECK_THAT(error_of(replace(s, "Frames: 2", "Frames: two")), Contains("clip.bvh:17:") && Contains("'two'"));
  // Structure.
  CHECK_THAT(error_of(replace(s, "\t\tOFFSET 0 10 0\n", "")), Contains("clip.bvh:6:") && Contains("no OFFSET"));
  CHECK_THAT(error_of(replace(s, "JOINT Spine", "JOINT Hips")), Contains("clip.bvh:6:") && Contains("twice"));
  CHECK_THAT(error_of(replace(s, "MOTION", "ROOT Other")), Contains("clip.bvh:16:") && Contains("second ROOT"));
}

TEST_CASE("BVH: read_bvh names the file; a missing file is an error") {
  const std::string path = std::string(DG_BINARY_DIR) + "/test_bvh_bad.bvh";
  std::ofstream(path) << replace(kSmall, "0 45 0", "0 45");
  CHECK_THROWS_WITH(read_bvh(path), Catch::Contains(path + ":20:"));
  CHECK_THROWS_WITH(read_bvh(path + ".absent"), Catch::Contains("cannot open"));
  std::filesystem::remove(path);
}

TEST_CASE("BVH writer: the ZeroEGGS layout, re-read exactly, written atomically") {
  const Bvh src = parse_bvh(kSmall, "small.bvh");
  const Motion m = motion_from_bvh(src);
  const Bvh out = motion_to_bvh(m);
  const std::string text = format_bvh(out);
  CHECK_THAT(text, Catch::Contains("CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"));
  CHECK_THAT(text, Catch::Contains("\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0.000000 0.000000 0.000000\n\t\t}\n"));
  CHECK_THAT(text, Catch::Contains("MOTION\nFrames: 2\nFrame Time: 0.016667\n"));
  const Bvh back = parse_bvh(text, "written.bvh");
  REQUIRE(back.channels == src.channels);
  for (int64_t t = 0; t < 2; ++t)
    for (int c = 0; c < src.channels; ++c) CHECK(back.row(t)[c] == Approx(src.row(t)[c]).margin(1e-6));

  const std::string path = std::string(DG_BINARY_DIR) + "/test_bvh_written.bvh";
  write_bvh(path, out);
  CHECK(read_bvh(path).frames == 2);
  // A failed write leaves the existing file alone and no temporary behind.
  Bvh broken = out;
  broken.motion.pop_back();
  CHECK_THROWS_AS(write_bvh(path, broken), Error);
  CHECK(read_bvh(path).frames == 2);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(DG_BINARY_DIR))
    if (e.path().filename().string().find("test_bvh_written") != std::string::npos) ++files;
  CHECK(files == 1);
  std::filesystem::remove(path);
}

TEST_CASE("BVH writer: a joint order that is not depth-first is refused") {
  Skeleton s;
  s.names = {"Hips", "A", "B", "A1"};
  s.parents = {-1, 0, 0, 1};  // A1 (child of A) after B: not the order a file lists joints in
  s.offsets.assign(4, Vec3::Zero());
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("depth-first"));
  CHECK_NOTHROW(zeggs_skeleton().validate());
  CHECK(zeggs_skeleton().joints() == 75);
}
