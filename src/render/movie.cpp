#include "render/movie.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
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

// Draws frames on a thread of its own while the caller encodes them, so drawing (Cairo) and
// encoding (colour conversion, libx264) overlap on two cores. A ring of canvases circulates:
// the drawer fills canvas k % ring once the caller has released frame k - ring.
class DrawAhead {
 public:
  using DrawFn = std::function<void(Canvas&, int64_t frame)>;
  DrawAhead(int64_t frames, int ring, int width, int height, DrawFn draw) : frames_(frames), draw_(std::move(draw)) {
    for (int i = 0; i < ring; ++i) ring_.push_back(std::make_unique<Canvas>(width, height));
    thread_ = std::thread([this] { run(); });
  }
  ~DrawAhead() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  // Frame k, once drawn (rethrows the drawer's error).
  const Canvas& wait(int64_t k) {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [&] { return drawn_ > k || error_; });
    if (error_) std::rethrow_exception(error_);
    return *ring_[k % ring_.size()];
  }
  void release(int64_t k) {
    {
      std::lock_guard<std::mutex> lock(m_);
      released_ = k + 1;
    }
    cv_.notify_all();
  }
  double draw_cpu_seconds() const { return cpu_; }  // valid after the last wait()

 private:
  void run() {
    try {
      for (int64_t k = 0; k < frames_; ++k) {
        {
          std::unique_lock<std::mutex> lock(m_);
          cv_.wait(lock, [&] { return stop_ || k - released_ < static_cast<int64_t>(ring_.size()); });
          if (stop_) return;
        }
        const double c0 = cpu_time(CLOCK_THREAD_CPUTIME_ID);
        draw_(*ring_[k % ring_.size()], k);
        {
          std::lock_guard<std::mutex> lock(m_);
          cpu_ += cpu_time(CLOCK_THREAD_CPUTIME_ID) - c0;
          drawn_ = k + 1;
        }
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(m_);
      error_ = std::current_exception();
      cv_.notify_all();
    }
  }

  const int64_t frames_;
  DrawFn draw_;
  std::vector<std::unique_ptr<Canvas>> ring_;
  std::mutex m_;
  std::condition_variable cv_;
  int64_t drawn_ = 0, released_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  double cpu_ = 0;
  std::thread thread_;  // last: started when everything above exists
};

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
  Canvas background(r.width, r.height);
  draw_scene_background(background, layout, r.figures);
  RenderStats st;
  const double cpu0 = cpu_time(CLOCK_PROCESS_CPUTIME_ID);
  const auto t0 = Clock::now();
  write_atomically(path, [&](const std::string& tmp) {
    VideoWriter writer(tmp, vs, r.audio ? &audio : nullptr, frames / vs.fps);
    st.encoder = writer.video_encoder();
    DrawAhead drawer(frames, 3, r.width, r.height, [&](Canvas& canvas, int64_t k) {
      canvas.copy_from(background);
      draw_scene_moment(canvas, layout, r.figures, r.start + k / vs.fps);
    });
    for (int64_t k = 0; k < frames; ++k) {
      writer.add_frame(drawer.wait(k));
      drawer.release(k);
    }
    writer.finish();
    st.draw_cpu_seconds = drawer.draw_cpu_seconds();
  });
  st.wall_seconds = since(t0);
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
