#include "render/media_info.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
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
