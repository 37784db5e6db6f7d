#include "render/media_info.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include <cstdio>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

const MediaStream* MediaInfo::first(const std::string& type) const {
  for (const MediaStream& s : streams)
    if (s.type == type) return &s;
  return nullptr;
}

MediaInfo probe_media(const std::string& path) {
  AVFormatContext* fmt = nullptr;
  int ret = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
  auto fail = [&](const char* what) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
    av_strerror(ret, buf, sizeof buf);
    if (fmt) avformat_close_input(&fmt);
    DG_FAIL(path, ": ", what, ": ", buf);
  };
  if (ret < 0) fail("cannot open");
  if ((ret = avformat_find_stream_info(fmt, nullptr)) < 0) fail("cannot read the streams");
  MediaInfo info;
  info.format = fmt->iformat->name;
  info.seconds = fmt->duration > 0 ? fmt->duration / double(AV_TIME_BASE) : 0;
  std::vector<int64_t> end(fmt->nb_streams, 0);  // (streams) latest pts + duration, stream time base
  for (unsigned i = 0; i < fmt->nb_streams; ++i) {
    const AVCodecParameters* p = fmt->streams[i]->codecpar;
    MediaStream s;
    const char* type = av_get_media_type_string(p->codec_type);
    s.type = type ? type : "unknown";
    s.codec = avcodec_get_name(p->codec_id);
    s.width = p->width, s.height = p->height;
    const AVRational r = fmt->streams[i]->avg_frame_rate;
    s.fps = r.den > 0 ? av_q2d(r) : 0;
    s.sample_rate = p->sample_rate;
    s.channels = p->ch_layout.nb_channels;
    info.streams.push_back(s);
  }
  AVPacket* pkt = av_packet_alloc();
  while ((ret = av_read_frame(fmt, pkt)) >= 0) {
    const int i = pkt->stream_index;
    ++info.streams[i].packets;
    if (pkt->pts != AV_NOPTS_VALUE) end[i] = std::max(end[i], pkt->pts + pkt->duration);
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  if (ret != AVERROR_EOF) fail("cannot read the packets");
  for (unsigned i = 0; i < fmt->nb_streams; ++i) {
    const AVStream* st = fmt->streams[i];
    const int64_t start = st->start_time != AV_NOPTS_VALUE ? st->start_time : 0;
    info.streams[i].seconds = (end[i] - start) * av_q2d(st->time_base);
  }
  avformat_close_input(&fmt);
  return info;
}

RgbImage decode_video_frame(const std::string& path, int64_t index) {
  AVFormatContext* fmt = nullptr;
  AVCodecContext* dec = nullptr;
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  SwsContext* sws = nullptr;
  auto cleanup = [&] {
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&pkt);
    avcodec_free_context(&dec);
    if (fmt) avformat_close_input(&fmt);
  };
  RgbImage img;
  try {
    DG_CHECK(avformat_open_input(&fmt, path.c_str(), nullptr, nullptr) >= 0, path, ": cannot open");
    DG_CHECK(avformat_find_stream_info(fmt, nullptr) >= 0, path, ": cannot read the streams");
    const int vs = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    DG_CHECK(vs >= 0, path, ": no video stream");
    const AVCodec* codec = avcodec_find_decoder(fmt->streams[vs]->codecpar->codec_id);
    DG_CHECK(codec, path, ": no decoder for ", avcodec_get_name(fmt->streams[vs]->codecpar->codec_id));
    dec = avcodec_alloc_context3(codec);
    avcodec_parameters_to_context(dec, fmt->streams[vs]->codecpar);
    DG_CHECK(avcodec_open2(dec, codec, nullptr) >= 0, path, ": cannot open the decoder");
    int64_t seen = 0;
    bool got = false, flushing = false;
    while (!got) {
      if (!flushing) {
        const int r = av_read_frame(fmt, pkt);
        if (r < 0) {
          flushing = true;
          avcodec_send_packet(dec, nullptr);
        } else {
          if (pkt->stream_index == vs) avcodec_send_packet(dec, pkt);
          av_packet_unref(pkt);
        }
      }
      for (;;) {
        const int r = avcodec_receive_frame(dec, frame);
        if (r < 0) {
          DG_CHECK(!(flushing && r == AVERROR_EOF), path, ": frame ", index, " is past the last (", seen, " frames)");
          break;
        }
        if (seen++ == index) {
          got = true;
          break;
        }
      }
    }
    img.width = frame->width, img.height = frame->height;
    img.rgb.resize(static_cast<size_t>(img.width) * img.height * 3);
    sws = sws_getContext(frame->width, frame->height, static_cast<AVPixelFormat>(frame->format), frame->width,
                         frame->height, AV_PIX_FMT_RGB24, SWS_BICUBIC, nullptr, nullptr, nullptr);
    DG_CHECK(sws, path, ": cannot convert the decoded frame");
    const int cs = frame->colorspace == AVCOL_SPC_BT709 ? SWS_CS_ITU709 : SWS_CS_DEFAULT;
    sws_setColorspaceDetails(sws, sws_getCoefficients(cs), frame->color_range == AVCOL_RANGE_JPEG,
                             sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
    uint8_t* dst[1] = {img.rgb.data()};
    const int stride[1] = {img.width * 3};
    sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, stride);
  } catch (...) {
    cleanup();
    throw;
  }
  cleanup();
  return img;
}

std::string describe(const MediaInfo& info) {
  std::string out;
  char buf[256];
  for (const MediaStream& s : info.streams) {
    if (s.type == "video")
      std::snprintf(buf, sizeof buf, "video %s %dx%d %.4g fps, %lld frames, %.2f s\n", s.codec.c_str(), s.width,
                    s.height, s.fps, static_cast<long long>(s.packets), s.seconds);
    else if (s.type == "audio")
      std::snprintf(buf, sizeof buf, "audio %s %d Hz %d channel(s), %.2f s\n", s.codec.c_str(), s.sample_rate,
                    s.channels, s.seconds);
    else
      std::snprintf(buf, sizeof buf, "%s %s\n", s.type.c_str(), s.codec.c_str());
    out += buf;
  }
  return out;
}

DG_NAMESPACE_END
