#include "render/video_writer.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "render/names.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// The frame rate as a rational: whole rates exactly, NTSC-style rates as n·1000/1001.
AVRational rate_of(double fps) {
  const double whole = std::round(fps);
  if (std::abs(fps - whole) < 1e-3 * fps) return {static_cast<int>(whole), 1};
  const double ntsc = std::round(fps * 1.001);
  if (std::abs(fps - ntsc / 1.001) < 1e-4 * fps) return {static_cast<int>(ntsc) * 1000, 1001};
  return av_d2q(fps, 1 << 16);
}

// A 256-colour palette for GIF by popularity over 15-bit colour cells, with every cell mapped
// to its nearest palette entry. Drawn frames have few colours (flat fills with anti-aliased
// edges), so the most frequent cells of one frame cover the animation well.
struct Palette {
  std::array<uint32_t, 256> argb{};  // 0xAARRGGBB, as libavcodec's PAL8 wants
  std::vector<uint8_t> index_of_cell = std::vector<uint8_t>(1 << 15);  // (32768) cell -> entry

  static int cell(const uint8_t* bgrx) { return (bgrx[2] >> 3) << 10 | (bgrx[1] >> 3) << 5 | bgrx[0] >> 3; }

  explicit Palette(const Canvas& c) {
    std::vector<int64_t> count(1 << 15, 0);  // (32768)
    std::vector<std::array<int64_t, 3>> sum(1 << 15, {0, 0, 0});
    for (int y = 0; y < c.height(); ++y) {
      const uint8_t* row = c.pixels() + static_cast<size_t>(y) * c.stride();
      for (int x = 0; x < c.width(); ++x) {
        const uint8_t* p = row + 4 * x;
        const int k = cell(p);
        ++count[k];
        sum[k][0] += p[2], sum[k][1] += p[1], sum[k][2] += p[0];
      }
    }
    std::vector<int> cells(1 << 15);
    for (int k = 0; k < (1 << 15); ++k) cells[k] = k;
    std::partial_sort(cells.begin(), cells.begin() + 256, cells.end(),
                      [&](int a, int b) { return count[a] > count[b]; });
    std::vector<std::array<int, 3>> rgb(256);
    int used = 0;
    for (int e = 0; e < 256 && count[cells[e]] > 0; ++e, ++used)
      for (int ch = 0; ch < 3; ++ch) rgb[e][ch] = static_cast<int>(sum[cells[e]][ch] / count[cells[e]]);
    // Unused entries: a grey ramp, so colours a later frame brings still map somewhere near.
    for (int e = used; e < 256; ++e) rgb[e] = {(e - used) * 255 / std::max(1, 255 - used), 0, 0}, rgb[e][1] = rgb[e][2] = rgb[e][0];
    for (int e = 0; e < 256; ++e)
      argb[e] = 0xFF000000u | uint32_t(rgb[e][0]) << 16 | uint32_t(rgb[e][1]) << 8 | uint32_t(rgb[e][2]);
    for (int k = 0; k < (1 << 15); ++k) {
      const int r = ((k >> 10) & 31) * 8 + 4, g = ((k >> 5) & 31) * 8 + 4, b = (k & 31) * 8 + 4;
      int best = 0, best_d = 1 << 30;
      for (int e = 0; e < 256; ++e) {
        // Weighted RGB distance (green counts most to the eye).
        const int dr = r - rgb[e][0], dg = g - rgb[e][1], db = b - rgb[e][2];
        const int d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;
        if (d < best_d) best_d = d, best = e;
      }
      index_of_cell[k] = static_cast<uint8_t>(best);
    }
  }
};

}  // namespace

struct VideoWriter::State {
  std::string path;
  VideoSettings settings;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* venc = nullptr;
  AVCodecContext* aenc = nullptr;
  AVStream* vst = nullptr;
  AVStream* ast = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* vframe = nullptr;
  AVFrame* aframe = nullptr;
  AVPacket* pkt = nullptr;
  int64_t frames = 0;
  std::vector<float> audio;  // (N,) mono at aenc->sample_rate, cut to the video's length
  int64_t audio_sent = 0;    // samples already given to the encoder
  std::unique_ptr<Palette> palette;
  bool finished = false;

  void check(int ret, const char* what) const {
    DG_CHECK(ret >= 0, path, ": ", what, ": ", av_error(ret));
  }

  // Sends a frame (null = flush) and writes every packet the encoder has ready.
  void encode(AVCodecContext* c, AVStream* st, AVFrame* frame) {
    check(avcodec_send_frame(c, frame), "encoding");
    for (;;) {
      const int ret = avcodec_receive_packet(c, pkt);
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      check(ret, "encoding");
      av_packet_rescale_ts(pkt, c->time_base, st->time_base);
      pkt->stream_index = st->index;
      check(av_interleaved_write_frame(fmt, pkt), "writing");
    }
  }

  // Audio up to `samples` (whole encoder frames only, unless `all`).
  void send_audio(int64_t samples, bool all) {
    if (!aenc) return;
    const int64_t end = std::min<int64_t>(samples, audio.size());
    const int n = aenc->frame_size;
    while (audio_sent < end && (all || audio_sent + n <= end)) {
      const int take = static_cast<int>(std::min<int64_t>(n, end - audio_sent));
      check(av_frame_make_writable(aframe), "audio frame");
      aframe->nb_samples = take;
      std::memcpy(aframe->data[0], audio.data() + audio_sent, sizeof(float) * take);
      aframe->pts = audio_sent;
      audio_sent += take;
      encode(aenc, ast, aframe);
    }
  }

  ~State() {
    if (fmt && fmt->pb) avio_closep(&fmt->pb);
    avformat_free_context(fmt);
    avcodec_free_context(&venc);
    avcodec_free_context(&aenc);
    sws_freeContext(sws);
    av_frame_free(&vframe);
    av_frame_free(&aframe);
    av_packet_free(&pkt);
  }
};

VideoFormat video_format_of(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  if (ext == ".mp4") return VideoFormat::Mp4;
  if (ext == ".gif") return VideoFormat::Gif;
  DG_FAIL(path, ": unknown video extension '", ext, "' (use .mp4 or .gif)");
}

VideoWriter::VideoWriter(const std::string& path, const VideoSettings& vs, const Audio* audio, double max_audio_seconds)
    : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.path = path;
  s.settings = vs;
  av_log_set_level(AV_LOG_ERROR);  // libx264's per-run statistics are not for our users
  DG_CHECK(vs.width > 0 && vs.height > 0 && vs.width % 2 == 0 && vs.height % 2 == 0, path,
           ": the video size must be even, got ", vs.width, "x", vs.height);
  DG_CHECK(vs.fps > 0 && std::isfinite(vs.fps), path, ": frame rate ", vs.fps);
  const bool gif = vs.format == VideoFormat::Gif;
  s.check(avformat_alloc_output_context2(&s.fmt, nullptr, gif ? "gif" : "mp4", path.c_str()), "output format");
  s.pkt = av_packet_alloc();
  const AVRational rate = rate_of(vs.fps);

  // Video.
  const AVCodec* vcodec = gif ? avcodec_find_encoder(AV_CODEC_ID_GIF) : avcodec_find_encoder_by_name("libx264");
  if (!vcodec && !gif) vcodec = avcodec_find_encoder(AV_CODEC_ID_H264);
  DG_CHECK(vcodec, path, ": this libavcodec has no ", gif ? "GIF" : "H.264", " encoder");
  s.venc = avcodec_alloc_context3(vcodec);
  s.venc->width = vs.width;
  s.venc->height = vs.height;
  s.venc->time_base = av_inv_q(rate);
  s.venc->framerate = rate;
  s.venc->pix_fmt = gif ? AV_PIX_FMT_PAL8 : AV_PIX_FMT_YUV420P;
  s.venc->thread_count = vs.threads > 0 ? vs.threads : num_threads();
  if (!gif) {
    s.venc->gop_size = std::max(1, static_cast<int>(std::lround(2 * vs.fps)));
    // Tagged BT.709 (and converted so below): players assume it for HD pictures anyway.
    s.venc->colorspace = AVCOL_SPC_BT709;
    s.venc->color_primaries = AVCOL_PRI_BT709;
    s.venc->color_trc = AVCOL_TRC_BT709;
    s.venc->color_range = AVCOL_RANGE_MPEG;
  }
  if (s.fmt->oformat->flags & AVFMT_GLOBALHEADER) s.venc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* vopts = nullptr;
  if (!gif && std::string(vcodec->name) == "libx264") {
    av_dict_set(&vopts, "preset", vs.preset.c_str(), 0);
    av_dict_set(&vopts, "tune", "animation", 0);  // flat colours and sharp edges
    av_dict_set_int(&vopts, "crf", vs.crf, 0);
  }
  const int vret = avcodec_open2(s.venc, vcodec, &vopts);
  av_dict_free(&vopts);
  s.check(vret, "opening the video encoder");
  s.vst = avformat_new_stream(s.fmt, nullptr);
  s.check(avcodec_parameters_from_context(s.vst->codecpar, s.venc), "video stream");
  s.vst->time_base = s.venc->time_base;
  s.vst->avg_frame_rate = rate;
  s.vframe = av_frame_alloc();
  s.vframe->format = s.venc->pix_fmt;
  s.vframe->width = vs.width;
  s.vframe->height = vs.height;
  s.check(av_frame_get_buffer(s.vframe, 0), "video frame");
  if (!gif) {
    s.sws = sws_getContext(vs.width, vs.height, AV_PIX_FMT_BGR0, vs.width, vs.height, AV_PIX_FMT_YUV420P,
                           SWS_BICUBIC, nullptr, nullptr, nullptr);
    DG_CHECK(s.sws, path, ": cannot set up the colour conversion");
    const int* rgb = sws_getCoefficients(SWS_CS_DEFAULT);
    sws_setColorspaceDetails(s.sws, rgb, 1, sws_getCoefficients(SWS_CS_ITU709), 0, 0, 1 << 16, 1 << 16);
  }

  // Audio: the speech as AAC (MP4 only).
  if (audio && !gif && !audio->samples.empty()) {
    const AVCodec* acodec = avcodec_find_encoder(AV_CODEC_ID_AAC);
    DG_CHECK(acodec, path, ": this libavcodec has no AAC encoder");
    s.aenc = avcodec_alloc_context3(acodec);
    // The file's rate when AAC supports it, else 48 kHz (resampled by the data layer's soxr).
    int rate_hz = 48000;
    for (const int* r = acodec->supported_samplerates; r && *r; ++r)
      if (*r == audio->rate) rate_hz = audio->rate;
    s.audio = rate_hz == audio->rate ? audio->samples : resample(audio->samples, audio->rate, rate_hz);
    if (max_audio_seconds > 0)
      s.audio.resize(std::min<size_t>(s.audio.size(), static_cast<size_t>(std::llround(max_audio_seconds * rate_hz))));
    s.aenc->sample_fmt = AV_SAMPLE_FMT_FLTP;
    s.aenc->sample_rate = rate_hz;
    av_channel_layout_default(&s.aenc->ch_layout, 1);
    s.aenc->bit_rate = 96000;
    s.aenc->time_base = {1, rate_hz};
    if (s.fmt->oformat->flags & AVFMT_GLOBALHEADER) s.aenc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    s.check(avcodec_open2(s.aenc, acodec, nullptr), "opening the AAC encoder");
    s.ast = avformat_new_stream(s.fmt, nullptr);
    s.check(avcodec_parameters_from_context(s.ast->codecpar, s.aenc), "audio stream");
    s.ast->time_base = s.aenc->time_base;
    s.aframe = av_frame_alloc();
    s.aframe->format = AV_SAMPLE_FMT_FLTP;
    s.aframe->sample_rate = rate_hz;
    s.check(av_channel_layout_copy(&s.aframe->ch_layout, &s.aenc->ch_layout), "audio layout");
    s.aframe->nb_samples = s.aenc->frame_size > 0 ? s.aenc->frame_size : 1024;
    if (s.aenc->frame_size <= 0) s.aenc->frame_size = s.aframe->nb_samples;
    s.check(av_frame_get_buffer(s.aframe, 0), "audio frame");
  }

  s.check(avio_open(&s.fmt->pb, path.c_str(), AVIO_FLAG_WRITE), "cannot open for writing");
  AVDictionary* mopts = nullptr;
  if (!gif) av_dict_set(&mopts, "movflags", "+faststart", 0);  // index first: plays while downloading
  const int hret = avformat_write_header(s.fmt, &mopts);
  av_dict_free(&mopts);
  s.check(hret, "writing the header");
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::add_frame(const Canvas& canvas) {
  State& s = *s_;
  DG_CHECK(!s.finished, s.path, ": add_frame after finish");
  DG_CHECK(canvas.width() == s.settings.width && canvas.height() == s.settings.height, s.path, ": a ", canvas.width(),
           "x", canvas.height(), " frame for a ", s.settings.width, "x", s.settings.height, " video");
  s.check(av_frame_make_writable(s.vframe), "video frame");
  if (s.sws) {
    const uint8_t* src[1] = {canvas.pixels()};
    const int stride[1] = {canvas.stride()};
    sws_scale(s.sws, src, stride, 0, canvas.height(), s.vframe->data, s.vframe->linesize);
  } else {
    if (!s.palette) s.palette = std::make_unique<Palette>(canvas);
    std::memcpy(s.vframe->data[1], s.palette->argb.data(), 256 * sizeof(uint32_t));
    for (int y = 0; y < canvas.height(); ++y) {
      const uint8_t* row = canvas.pixels() + static_cast<size_t>(y) * canvas.stride();
      uint8_t* out = s.vframe->data[0] + static_cast<size_t>(y) * s.vframe->linesize[0];
      for (int x = 0; x < canvas.width(); ++x) out[x] = s.palette->index_of_cell[Palette::cell(row + 4 * x)];
    }
  }
  s.vframe->pts = s.frames++;
  s.encode(s.venc, s.vst, s.vframe);
  // Keep the audio level with the video, so the muxer interleaves without buffering much.
  if (s.aenc) s.send_audio(av_rescale_q(s.frames, s.venc->time_base, s.aenc->time_base), false);
}

void VideoWriter::finish() {
  State& s = *s_;
  DG_CHECK(!s.finished, s.path, ": finish called twice");
  DG_CHECK(s.frames > 0, s.path, ": no frames to write");
  s.encode(s.venc, s.vst, nullptr);
  if (s.aenc) {
    s.send_audio(static_cast<int64_t>(s.audio.size()), true);
    s.encode(s.aenc, s.ast, nullptr);
  }
  s.check(av_write_trailer(s.fmt), "writing the trailer");
  s.check(avio_closep(&s.fmt->pb), "closing");
  s.finished = true;
}

std::string VideoWriter::video_encoder() const {
  return s_->settings.format == VideoFormat::Gif ? "" : s_->venc->codec->name;
}

DG_NAMESPACE_END
