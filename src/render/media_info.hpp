// What a media file holds, read back by demuxing it with FFmpeg's libraries: its container, and
// per stream the codec, picture size or sample rate, packet count and duration. dg-render prints
// it for what it wrote; the tests check videos with it.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct MediaStream {
  std::string type;   // "video", "audio", ...
  std::string codec;  // "h264", "aac", "gif", ...
  int width = 0, height = 0;
  double fps = 0;       // video: average frame rate
  int sample_rate = 0;  // audio
  int channels = 0;     // audio
  int64_t packets = 0;  // counted by reading the whole file
  double seconds = 0;   // from the last packet's end (pts + duration)
};

struct MediaInfo {
  std::string format;  // the demuxer's name, e.g. "mov,mp4,m4a,3gp,3g2,mj2"
  double seconds = 0;  // the container's duration
  std::vector<MediaStream> streams;
  const MediaStream* first(const std::string& type) const;  // null when there is none
};

// A dg::Error naming the file when it cannot be opened or demuxed.
MediaInfo probe_media(const std::string& path);

// Frame `index` (0-based) of the first video stream, decoded and converted to RGB (the
// stream's tagged colour space, BT.601 when untagged): (height, width, 3) bytes, row-major.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // (height, width, 3)
  std::array<uint8_t, 3> at(int x, int y) const {
    const uint8_t* p = rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
    return {p[0], p[1], p[2]};
  }
};
RgbImage decode_video_frame(const std::string& path, int64_t index);

// One line per stream, e.g. "video h264 1280x720 30 fps, 2065 frames, 68.83 s".
std::string describe(const MediaInfo& info);

DG_NAMESPACE_END
