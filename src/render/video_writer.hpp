// Writing frames as a video file with FFmpeg's libraries, in this process (no ffmpeg program):
// MP4 = H.264 (libx264 when libavcodec has it, as Debian's does) + the speech as AAC, or GIF
// (one 256-colour palette for the whole animation, chosen from the first frame). It writes to
// exactly the path it is given; callers wrap it in write_atomically (tensor/atomic_file.hpp) so
// that a failure leaves no half-written file under the real name.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "data/audio_io.hpp"
#include "render/canvas.hpp"

DG_NAMESPACE_BEGIN

enum class VideoFormat { Mp4, Gif };

struct VideoSettings {
  VideoFormat format = VideoFormat::Mp4;
  int width = 0, height = 0;  // even
  double fps = 0;             // frames per second (a near-integer rate is rounded to it)
  int crf = 20;               // H.264 quality (lower = better, bigger)
  std::string preset = "veryfast";
  int threads = 0;            // encoder threads; 0 = the program's thread count
};

class VideoWriter {
 public:
  // `audio` (may be null) is muxed into an MP4 as AAC, cut to `max_audio_seconds` when > 0.
  VideoWriter(const std::string& path, const VideoSettings& settings, const Audio* audio = nullptr,
              double max_audio_seconds = 0);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void add_frame(const Canvas& canvas);  // canvas size == settings' size
  void finish();                         // flushes the encoders, writes the trailer, closes the file
  // Which H.264 encoder libavcodec provided ("libx264", ...), empty for GIF.
  std::string video_encoder() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// Whether `path` ends in .mp4 (any case) or .gif; a dg::Error naming the extension otherwise.
VideoFormat video_format_of(const std::string& path);

DG_NAMESPACE_END
