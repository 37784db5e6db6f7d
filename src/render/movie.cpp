#include "render/movie.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>

#include "render/canvas.hpp"
#include "render/scene.hpp"
#include "render/video_writer.hpp"
#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double cpu_time(clockid_t which) {
  timespec ts{};
  clock_gettime(which, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void check_request(const RenderRequest& r) {
  DG_CHECK(!r.figures.empty(), "nothing to render: no motion given");
  DG_CHECK(!r.views.empty(), "nothing to render: no view chosen");
  for (const Figure* f : r.figures) DG_CHECK(f && f->frames > 0, "cannot render an empty motion");
}

}  // namespace

double duration_of(const std::vector<const Figure*>& figures) {
  double d = 0;
  for (const Figure* f : figures) d = std::max(d, f->seconds());
  return d;
}

RenderStats render_video(const std::string& path, const RenderRequest& r) {
  check_request(r);
  VideoSettings vs;
  vs.format = video_format_of(path);
  vs.width = r.width, vs.height = r.height;
  vs.fps = r.fps > 0 ? r.fps : r.figures[0]->fps;
  vs.crf = r.crf, vs.preset = r.preset;
  const double total = duration_of(r.figures);
  DG_CHECK(r.start >= 0 && r.start < total, "--start ", r.start, " s is outside the motion (", total, " s)");
  DG_CHECK(r.duration >= 0, "--duration ", r.duration, " s");
  const double duration = r.duration > 0 ? std::min(r.duration, total - r.start) : total - r.start;
  // A motion of F frames at its own rate gives F frames at that rate.
  const int64_t frames = std::max<int64_t>(1, std::llround(duration * vs.fps));
  // The speech from `start`: the writer cuts it to the video's length.
  Audio audio;
  if (r.audio) {
    audio.rate = r.audio->rate;
    const size_t first = std::min(r.audio->samples.size(), static_cast<size_t>(std::llround(r.start * audio.rate)));
    audio.samples.assign(r.audio->samples.begin() + first, r.audio->samples.end());
  }
  const Rect full{0, 0, double(r.width), double(r.height)};
  const SceneLayout layout = layout_scene(r.figures, r.views, full);
  Canvas background(r.width, r.height), canvas(r.width, r.height);
  draw_scene_background(background, layout, r.figures);
  RenderStats st;
  const double cpu0 = cpu_time(CLOCK_PROCESS_CPUTIME_ID);
  write_atomically(path, [&](const std::string& tmp) {
    VideoWriter writer(tmp, vs, r.audio ? &audio : nullptr, frames / vs.fps);
    st.encoder = writer.video_encoder();
    for (int64_t k = 0; k < frames; ++k) {
      const auto t0 = Clock::now();
      const double c0 = cpu_time(CLOCK_THREAD_CPUTIME_ID);
      canvas.copy_from(background);
      draw_scene_moment(canvas, layout, r.figures, r.start + k / vs.fps);
      st.draw_cpu_seconds += cpu_time(CLOCK_THREAD_CPUTIME_ID) - c0;
      const auto t1 = Clock::now();
      writer.add_frame(canvas);
      st.draw_seconds += std::chrono::duration<double>(t1 - t0).count();
      st.encode_seconds += since(t1);
    }
    const auto t2 = Clock::now();
    writer.finish();
    st.encode_seconds += since(t2);
  });
  st.cpu_seconds = cpu_time(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
  st.frames = frames;
  st.motion_seconds = frames / vs.fps;
  return st;
}

void render_png(const std::string& path, const RenderRequest& r, int64_t frame) {
  check_request(r);
  const Figure& first = *r.figures[0];
  DG_CHECK(frame >= 0 && frame < first.frames, "--frame ", frame, " is outside the motion's frames 0..",
           first.frames - 1, " (", first.label, ")");
  Canvas canvas(r.width, r.height);
  const SceneLayout layout = layout_scene(r.figures, r.views, Rect{0, 0, double(r.width), double(r.height)});
  draw_scene(canvas, layout, r.figures, frame / first.fps);
  canvas.write_png(path);
}

void render_sheet(const std::string& path, const RenderRequest& r, int count) {
  check_request(r);
  const Figure& first = *r.figures[0];
  DG_CHECK(count >= 1 && count <= 400, "--sheet ", count, ": give 1..400 frames");
  const int cols = static_cast<int>(std::ceil(std::sqrt(double(count)))), rows = (count + cols - 1) / cols;
  // Cells keep the shape of a single picture (width x height).
  const double cw = double(r.width) / cols, ch = cw * r.height / r.width;
  Canvas canvas(r.width, std::max(16, static_cast<int>(std::lround(ch * rows))));
  canvas.fill(canvas_colour());
  for (int k = 0; k < count; ++k) {
    const int64_t frame = count == 1 ? 0 : std::llround(double(k) * (first.frames - 1) / (count - 1));
    const Rect cell{(k % cols) * cw, (k / cols) * ch, cw, ch};
    const SceneLayout layout = layout_scene(r.figures, r.views, cell);
    draw_scene(canvas, layout, r.figures, frame / first.fps);
  }
  canvas.write_png(path);
}

DG_NAMESPACE_END
