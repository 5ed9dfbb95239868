// FFmpeg helpers shared by the video writer and reader: error text and RAII deleters for the
// libav* objects (io-internal; only io/video_*.cc include it).
#pragma once

#include <memory>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

namespace lcagent::ffmpeg {

// FFmpeg's warnings and errors go to lcagent's log at debug level (--verbose shows them) instead of
// stderr, where "[h264 @ 0x...] ..." lines stood beside lcagent's one-line error: every failure
// they describe is in the error lcagent throws. FFmpeg has one log callback per process; the
// reader and the writer set it when they open (ffmpeg_log.cc).
void RouteLogsToSpdlog();

// FFmpeg's message for an error code.
inline std::string AvError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof(buf));
  return buf;
}

struct CodecContextDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};

using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;

}  // namespace lcagent::ffmpeg
