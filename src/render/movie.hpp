// The three things dg-render writes, from figures already built: a video (MP4 with the speech,
// or GIF) of every frame, one frame as PNG, or a PNG contact sheet of frames spread over the
// motion. Each writes atomically (a temporary name, then rename).
#pragma once
#include <string>
#include <vector>

#include "data/audio_io.hpp"
#include "render/figure.hpp"
#include "render/view.hpp"

DG_NAMESPACE_BEGIN

struct RenderRequest {
  std::vector<const Figure*> figures;  // shown side by side, on a common clock
  std::vector<ViewSide> views = {ViewSide::Front, ViewSide::Side};
  int width = 1280, height = 720;  // pixels (a sheet: its width; each cell is width/columns)
  double fps = 0;                  // video frames per second; 0 = the first figure's rate
  double start = 0;                // video: seconds into the motion (and the audio) to begin at
  double duration = 0;             // video: seconds to render; 0 = to the end of the longest motion
  const Audio* audio = nullptr;    // MP4: muxed as AAC, cut to the video's length
  int crf = 20;                    // H.264 quality
  std::string preset = "veryfast";
};

struct RenderStats {
  int64_t frames = 0;          // video frames written
  double motion_seconds = 0;   // their duration
  double wall_seconds = 0;     // the whole render, drawing and encoding overlapped
  double draw_cpu_seconds = 0; // CPU time of the drawing thread (Cairo)
  double cpu_seconds = 0;      // CPU time of the whole process over the render, all threads
  std::string encoder;         // e.g. "libx264"
};

// The longest figure's duration, in seconds.
double duration_of(const std::vector<const Figure*>& figures);

// Every frame at `fps`, drawn on a thread of its own while the previous ones are encoded, (the first figure's rate by default) from `start` for `duration`, or until
// the longest figure ends.
RenderStats render_video(const std::string& path, const RenderRequest& request);
// Frame `frame` of the first figure (the others at the same time).
void render_png(const std::string& path, const RenderRequest& request, int64_t frame);
// `count` frames evenly spread from the first to the last, in a grid of about square shape.
void render_sheet(const std::string& path, const RenderRequest& request, int count);

DG_NAMESPACE_END
