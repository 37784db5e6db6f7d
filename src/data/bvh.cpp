#include "data/bvh.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {

constexpr double kMinFrameTime = 1e-3, kMaxFrameTime = 1.0;

constexpr const char* kChannelNames[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Parses a whole token as a number; accepts a leading '+'. Returns false for anything else.
bool parse_number(const char* first, const char* last, double& out) {
  if (first < last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

// Whitespace-separated tokens with their line numbers, over the header of a BVH file.
class Lexer {
 public:
  struct Token {
    std::string_view text;
    int64_t line;
  };

  Lexer(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  template <class... Args>
  [[noreturn]] void fail(int64_t line, const Args&... args) const {
    DG_FAIL(source_, ":", line, ": ", args...);
  }

  Token next(const char* expected) {
    skip_space();
    if (pos_ >= text_.size()) fail(line_, "unexpected end of file; expected ", expected);
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return {text_.substr(start, pos_ - start), line_};
  }

  Token peek(const char* expected) {
    const size_t p = pos_;
    const int64_t l = line_;
    Token t = next(expected);
    pos_ = p;
    line_ = l;
    return t;
  }

  void expect(std::string_view word) {
    const Token t = next(std::string(word).c_str());
    if (t.text != word) fail(t.line, "expected '", word, "', found '", t.text, "'");
  }

  double number(const char* what) {
    const Token t = next(what);
    double v;
    if (!parse_number(t.text.data(), t.text.data() + t.text.size(), v))
      fail(t.line, "expected ", what, ", found '", t.text, "'");
    if (!std::isfinite(v)) fail(t.line, what, " is not finite ('", t.text, "')");
    return v;
  }

  int64_t integer(const char* what) {
    const Token t = next(what);
    int64_t v;
    const auto [ptr, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (ec != std::errc() || ptr != t.text.data() + t.text.size())
      fail(t.line, "expected ", what, " (an integer), found '", t.text, "'");
    return v;
  }

  // The rest of the current line must be blank; then moves to the start of the next line.
  void end_line() {
    while (pos_ < text_.size() && is_blank(text_[pos_])) ++pos_;
    if (pos_ < text_.size() && text_[pos_] != '\n') {
      const Token t = next("end of line");
      fail(t.line, "unexpected '", t.text, "' after the frame time");
    }
    if (pos_ < text_.size()) ++pos_, ++line_;
  }

  size_t pos() const { return pos_; }
  int64_t line() const { return line_; }
  const std::string& source() const { return source_; }

 private:
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  const std::string& source_;
  size_t pos_ = 0;
  int64_t line_ = 1;
};

// Real skeletons nest a few dozen joints deep; the parser recurses once per level, so a
// (corrupt or hostile) file nesting deeper is refused before the stack runs out.
constexpr int kMaxJointDepth = 512;

struct JointNames {
  std::unordered_set<std::string> seen;
};

void parse_joint_body(Lexer& lx, Bvh& bvh, JointNames& names, int self, int depth, int64_t joint_line);

void parse_joint(Lexer& lx, Bvh& bvh, JointNames& names, int parent, int depth) {
  const Lexer::Token name = lx.next("a joint name");
  if (name.text == "{") lx.fail(name.line, "a joint has no name");
  if (depth > kMaxJointDepth)
    lx.fail(name.line, "joint '", name.text, "' is nested ", depth, " levels deep (at most ", kMaxJointDepth,
            " are supported: is a '}' missing?)");
  if (!names.seen.insert(std::string(name.text)).second)
    lx.fail(name.line, "the joint name '", name.text, "' appears twice");
  BvhJoint j;
  j.name = std::string(name.text);
  j.parent = parent;
  bvh.joints.push_back(std::move(j));
  parse_joint_body(lx, bvh, names, static_cast<int>(bvh.joints.size()) - 1, depth, name.line);
}

void parse_joint_body(Lexer& lx, Bvh& bvh, JointNames& names, int self, int depth, int64_t joint_line) {
  lx.expect("{");
  bool have_offset = false, have_channels = false;
  for (;;) {
    const Lexer::Token t = lx.next("'}' closing the joint");
    if (t.text == "}") break;
    BvhJoint& j = bvh.joints[self];
    if (t.text == "OFFSET") {
      if (have_offset) lx.fail(t.line, "joint '", j.name, "' has a second OFFSET");
      const double x = lx.number("an OFFSET value"), y = lx.number("an OFFSET value"), z = lx.number("an OFFSET value");
      bvh.joints[self].offset = Vec3(x, y, z);
      have_offset = true;
    } else if (t.text == "CHANNELS") {
      if (have_channels) lx.fail(t.line, "joint '", j.name, "' has a second CHANNELS line");
      const int64_t n = lx.integer("the channel count");
      if (n < 0 || n > 6) lx.fail(t.line, "joint '", j.name, "': CHANNELS ", n, " (a joint has 0 to 6 channels)");
      std::vector<BvhChannel> channels;
      for (int64_t k = 0; k < n; ++k) {
        const Lexer::Token c = lx.next("a channel name");
        int found = -1;
        for (int m = 0; m < 6; ++m)
          if (c.text == kChannelNames[m]) found = m;
        if (found < 0)
          lx.fail(c.line, "joint '", j.name, "': CHANNELS ", n, " lists ", k, " channel name", k == 1 ? "" : "s",
                  ", then '", c.text, "' (expected one of Xposition Yposition Zposition Xrotation Yrotation Zrotation)");
        for (BvhChannel prev : channels)
          if (static_cast<int>(prev) == found) lx.fail(c.line, "joint '", j.name, "': channel ", c.text, " listed twice");
        channels.push_back(static_cast<BvhChannel>(found));
      }
      bvh.joints[self].channels = std::move(channels);
      have_channels = true;
    } else if (t.text == "JOINT") {
      parse_joint(lx, bvh, names, self, depth + 1);
    } else if (t.text == "End") {
      lx.expect("Site");
      if (bvh.joints[self].end_site) lx.fail(t.line, "joint '", j.name, "' has a second End Site");
      lx.expect("{");
      lx.expect("OFFSET");
      const double x = lx.number("an OFFSET value"), y = lx.number("an OFFSET value"), z = lx.number("an OFFSET value");
      lx.expect("}");
      bvh.joints[self].end_site = Vec3(x, y, z);
    } else if (t.text == "ROOT" || t.text == "MOTION") {
      lx.fail(t.line, "'", t.text, "' inside joint '", j.name, "' (a '}' is missing)");
    } else {
      lx.fail(t.line, "unexpected '", t.text, "' in joint '", j.name, "'");
    }
  }
  if (!have_offset) lx.fail(joint_line, "joint '", bvh.joints[self].name, "' has no OFFSET");
}

// Parses motion lines [begin, end) of `lines` (offsets of line starts into text) into rows.
struct MotionChunkError {
  int64_t line = -1;
  std::string message;
};

void parse_motion_lines(std::string_view text, const std::vector<size_t>& starts, const std::vector<int64_t>& numbers,
                        int64_t begin, int64_t end, int channels, double* out, MotionChunkError& err) {
  for (int64_t r = begin; r < end; ++r) {
    const char* p = text.data() + starts[r];
    const char* line_end = static_cast<const char*>(std::memchr(p, '\n', text.data() + text.size() - p));
    if (!line_end) line_end = text.data() + text.size();
    double* row = out + r * channels;
    int count = 0;
    while (true) {
      while (p < line_end && is_blank(*p)) ++p;
      if (p >= line_end) break;
      const char* tok = p;
      while (p < line_end && !is_blank(*p)) ++p;
      double v;
      if (!parse_number(tok, p, v)) {
        err = {numbers[r], detail::concat("'", std::string_view(tok, p - tok), "' is not a number")};
        return;
      }
      if (!std::isfinite(v)) {
        err = {numbers[r], detail::concat("value ", count + 1, " is not finite ('", std::string_view(tok, p - tok), "')")};
        return;
      }
      if (count < channels) row[count] = v;
      ++count;
    }
    if (count != channels) {
      err = {numbers[r], detail::concat("a motion line has ", count, " values; the hierarchy declares ", channels,
                                        " channels")};
      return;
    }
  }
}

void append_number(std::string& s, double v) {
  char buf[64];
  if (v == 0) v = 0;  // no "-0.000000"
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  DG_CHECK(ec == std::errc(), "cannot format the number ", v);
  s.append(buf, ptr);
}

void format_joint(const Bvh& bvh, const std::vector<std::vector<int>>& children, int j, int depth, std::string& s) {
  const BvhJoint& joint = bvh.joints[j];
  const std::string ind(depth, '\t');
  s += ind + (j == 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + ind + "{\n" + ind + "\tOFFSET ";
  for (int a = 0; a < 3; ++a) append_number(s, joint.offset[a]), s += a < 2 ? " " : "\n";
  s += ind + "\tCHANNELS " + std::to_string(joint.channels.size());
  for (BvhChannel c : joint.channels) s += std::string(" ") + channel_name(c);
  s += "\n";
  for (int c : children[j]) format_joint(bvh, children, c, depth + 1, s);
  if (joint.end_site) {
    s += ind + "\tEnd Site\n" + ind + "\t{\n" + ind + "\t\tOFFSET ";
    for (int a = 0; a < 3; ++a) append_number(s, (*joint.end_site)[a]), s += a < 2 ? " " : "\n";
    s += ind + "\t}\n";
  }
  s += ind + "}\n";
}

}  // namespace

const char* channel_name(BvhChannel c) { return kChannelNames[static_cast<int>(c)]; }

void Bvh::index_channels() {
  channels = 0;
  for (BvhJoint& j : joints) {
    j.first_channel = channels;
    channels += static_cast<int>(j.channels.size());
  }
}

Skeleton Bvh::skeleton() const {
  Skeleton s;
  for (const BvhJoint& j : joints) {
    s.names.push_back(j.name);
    s.parents.push_back(j.parent);
    s.offsets.push_back(j.offset);
  }
  return s;
}

Bvh parse_bvh(std::string_view text, const std::string& source) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
      static_cast<unsigned char>(text[2]) == 0xBF)
    text.remove_prefix(3);  // a UTF-8 byte-order mark
  Lexer lx(text, source);
  Bvh bvh;
  bvh.source = source;
  lx.expect("HIERARCHY");
  lx.expect("ROOT");
  JointNames names;
  parse_joint(lx, bvh, names, -1, 1);
  {
    const Lexer::Token t = lx.next("MOTION");
    if (t.text == "ROOT") lx.fail(t.line, "a second ROOT: files with several skeletons are not supported");
    if (t.text != "MOTION") lx.fail(t.line, "expected 'MOTION' after the hierarchy, found '", t.text, "'");
  }
  bvh.index_channels();

  // "Frames: N" (also "Frames:N").
  {
    const Lexer::Token t = lx.next("'Frames:'");
    int64_t n = -1;
    if (t.text == "Frames:") {
      n = lx.integer("the number of frames");
    } else if (t.text.starts_with("Frames:")) {
      const std::string_view rest = t.text.substr(7);
      const auto [ptr, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), n);
      if (ec != std::errc() || ptr != rest.data() + rest.size()) lx.fail(t.line, "bad frame count '", t.text, "'");
    } else {
      lx.fail(t.line, "expected 'Frames:', found '", t.text, "'");
    }
    if (n < 0) lx.fail(t.line, "the number of frames is negative (", n, ")");
    bvh.frames = n;
  }
  // "Frame Time: t".
  {
    lx.expect("Frame");
    const Lexer::Token t = lx.next("'Time:'");
    double ft;
    if (t.text == "Time:") {
      ft = lx.number("the frame time");
    } else if (t.text.starts_with("Time:")) {
      const std::string_view rest = t.text.substr(5);
      if (!parse_number(rest.data(), rest.data() + rest.size(), ft) || !std::isfinite(ft))
        lx.fail(t.line, "bad frame time '", t.text, "'");
    } else {
      lx.fail(t.line, "expected 'Time:', found '", t.text, "'");
    }
    if (!(ft > 0)) lx.fail(t.line, "the frame time must be positive, not ", ft);
    // Motion capture runs at 1 to 1000 frames per second; a frame time beyond that range is a
    // corrupt file, and resampling it would ask for absurd amounts of memory.
    if (ft > kMaxFrameTime || ft < kMinFrameTime)
      lx.fail(t.line, "the frame time ", ft, " s is out of range (", kMinFrameTime, " to ", kMaxFrameTime,
              " s, i.e. 1000 to 1 frames per second)");
    bvh.frame_time = ft;
  }
  const int64_t frame_time_line = lx.line();
  lx.end_line();

  // The motion lines: find the non-blank ones, then parse them in parallel.
  std::vector<size_t> starts;  // offset of each motion line
  std::vector<int64_t> numbers;  // its line number
  // A motion line has at least two characters, so a huge "Frames:" cannot make us over-allocate.
  const size_t expected_lines = std::min<size_t>(static_cast<size_t>(bvh.frames), text.size() / 2 + 1);
  starts.reserve(expected_lines);
  numbers.reserve(expected_lines);
  int64_t line = lx.line();
  for (size_t p = lx.pos(); p < text.size(); ++line) {
    const char* nl = static_cast<const char*>(std::memchr(text.data() + p, '\n', text.size() - p));
    const size_t e = nl ? static_cast<size_t>(nl - text.data()) : text.size();
    size_t q = p;
    while (q < e && is_blank(text[q])) ++q;
    if (q < e) {
      if (static_cast<int64_t>(starts.size()) == bvh.frames)
        lx.fail(line, "more motion lines than 'Frames: ", bvh.frames, "'");
      starts.push_back(p);
      numbers.push_back(line);
    }
    p = e + 1;
  }
  if (static_cast<int64_t>(starts.size()) < bvh.frames)
    lx.fail(numbers.empty() ? frame_time_line : numbers.back(), "truncated motion: 'Frames: ", bvh.frames,
            "' but only ", starts.size(), " motion lines");

  bvh.motion.assign(static_cast<size_t>(bvh.frames) * bvh.channels, 0.0);
  const int nt = std::max(1, num_threads());
  std::vector<MotionChunkError> errors(nt);
  const int64_t chunks = std::min<int64_t>(nt, std::max<int64_t>(bvh.frames, 1));
  parallel_for(chunks, bvh.channels * (bvh.frames / chunks + 1) * 20, [&](int64_t b, int64_t e) {
    for (int64_t c = b; c < e; ++c)
      parse_motion_lines(text, starts, numbers, bvh.frames * c / chunks, bvh.frames * (c + 1) / chunks, bvh.channels,
                         bvh.motion.data(), errors[c]);
  });
  for (const MotionChunkError& err : errors)
    if (err.line >= 0) lx.fail(err.line, err.message);
  return bvh;
}

Bvh read_bvh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open the BVH file '", path, "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  DG_CHECK(!in.bad(), "error reading '", path, "'");
  return parse_bvh(ss.str(), path);
}

std::string format_bvh(const Bvh& bvh) {
  DG_CHECK(!bvh.joints.empty(), "format_bvh: no joints");
  DG_CHECK(bvh.frame_time > 0, "format_bvh: the frame time must be positive, not ", bvh.frame_time);
  int channels = 0;
  for (const BvhJoint& j : bvh.joints) channels += static_cast<int>(j.channels.size());
  DG_CHECK(channels == bvh.channels && bvh.motion.size() == static_cast<size_t>(bvh.frames) * channels,
           "format_bvh: the motion has ", bvh.motion.size(), " values for ", bvh.frames, " frames of ", channels,
           " channels");
  bvh.skeleton().validate();  // depth-first order, so that the motion columns follow the hierarchy
  std::vector<std::vector<int>> children(bvh.joints.size());
  for (size_t j = 1; j < bvh.joints.size(); ++j) children[bvh.joints[j].parent].push_back(static_cast<int>(j));

  std::string s = "HIERARCHY\n";
  format_joint(bvh, children, 0, 0, s);
  s += "MOTION\nFrames: " + std::to_string(bvh.frames) + "\nFrame Time: ";
  append_number(s, bvh.frame_time);
  s += "\n";
  s.reserve(s.size() + bvh.motion.size() * 11);
  for (int64_t t = 0; t < bvh.frames; ++t) {
    const double* row = bvh.row(t);
    for (int c = 0; c < channels; ++c) {
      append_number(s, row[c]);
      s += c + 1 < channels ? ' ' : '\n';
    }
  }
  return s;
}

void write_bvh(const std::string& path, const Bvh& bvh) {
  write_file_atomically(path, format_bvh(bvh));
}

DG_NAMESPACE_END
