#include "io/video_reader.h"

#include <filesystem>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
}

#include "core/error.h"
#include "io/ffmpeg_handles.h"

namespace lcagent {
namespace {

using ffmpeg::AvError;

struct InputDeleter {
  void operator()(AVFormatContext* f) const { avformat_close_input(&f); }
};

}  // namespace

struct VideoReader::Impl {
  std::string path, codec_name;
  int width = 0, height = 0, out_width = 0, out_height = 0;
  double fps = 0;
  std::int64_t frames = 0;
  int stream = -1;
  bool flushing = false, finished = false;
  // Declaration order = reverse destruction order: the demuxer (and file) goes last.
  std::unique_ptr<AVFormatContext, InputDeleter> format;
  ffmpeg::CodecContextPtr codec;
  ffmpeg::FramePtr frame;
  ffmpeg::PacketPtr packet;
  SwsContext* sws = nullptr;  // sws_getCachedContext may replace it; freed with the reader

  ~Impl() { sws_freeContext(sws); }

  std::string Where() const { return "video '" + path + "': "; }

  // Converts the decoded frame into `out` (RGB24, out size).
  void Convert(RgbImage& out) {
    sws = sws_getCachedContext(sws, frame->width, frame->height, static_cast<AVPixelFormat>(frame->format),
                               out_width, out_height, AV_PIX_FMT_RGB24, SWS_AREA, nullptr, nullptr, nullptr);
    if (sws == nullptr) throw Error(Where() + "cannot convert frame " + std::to_string(frames) + " to RGB");
    out = RgbImage(out_width, out_height);
    uint8_t* dst[1] = {out.pixels.data()};
    const int stride[1] = {3 * out_width};
    sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, stride);
  }
};

VideoReader::VideoReader(const std::string& path, int out_width, int out_height) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(m.Where() + "no such file");
  if (std::filesystem::file_size(path, ec) == 0) throw Error(m.Where() + "the file is empty, not a video");
  AVFormatContext* raw = nullptr;
  int r = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  if (r < 0) throw Error(m.Where() + "not a video FFmpeg can read (" + AvError(r) + ")");
  m.format.reset(raw);
  // FFmpeg shows any text file as ANSI art ("tty"): that is a text file, not a video.
  if (std::string(m.format->iformat->name) == "tty") throw Error(m.Where() + "a text file, not a video");
  r = avformat_find_stream_info(m.format.get(), nullptr);
  if (r < 0) throw Error(m.Where() + "not a video FFmpeg can read (no stream information: " + AvError(r) + ")");
  const AVCodec* decoder = nullptr;
  m.stream = av_find_best_stream(m.format.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (m.stream < 0) {
    throw Error(m.Where() + (m.stream == AVERROR_DECODER_NOT_FOUND ? "no decoder in this FFmpeg for its video stream"
                                                                    : "has no video stream (format " +
                                                                          std::string(m.format->iformat->name) + ")"));
  }
  const AVStream* st = m.format->streams[m.stream];
  m.codec.reset(avcodec_alloc_context3(decoder));
  if (!m.codec) throw Error(m.Where() + "out of memory allocating the decoder");
  r = avcodec_parameters_to_context(m.codec.get(), st->codecpar);
  if (r < 0) throw Error(m.Where() + "cannot copy the stream's codec parameters: " + AvError(r));
  m.codec->thread_count = 1;
  r = avcodec_open2(m.codec.get(), decoder, nullptr);
  if (r < 0) throw Error(m.Where() + "cannot open the " + decoder->name + " decoder: " + AvError(r));
  m.codec_name = decoder->name;
  m.width = m.codec->width;
  m.height = m.codec->height;
  if (m.width <= 0 || m.height <= 0) throw Error(m.Where() + "its video stream has no frame size");
  m.out_width = out_width > 0 ? out_width : m.width;
  m.out_height = out_height > 0 ? out_height : m.height;
  const AVRational rate = st->avg_frame_rate.num > 0 ? st->avg_frame_rate : st->r_frame_rate;
  m.fps = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 0.0;
  m.frame.reset(av_frame_alloc());
  m.packet.reset(av_packet_alloc());
  if (!m.frame || !m.packet) throw Error(m.Where() + "out of memory allocating frame/packet");
}

VideoReader::~VideoReader() = default;

bool VideoReader::Next(RgbImage& out) {
  Impl& m = *impl_;
  while (!m.finished) {
    int r = avcodec_receive_frame(m.codec.get(), m.frame.get());
    if (r == 0) {
      m.Convert(out);
      av_frame_unref(m.frame.get());
      ++m.frames;
      return true;
    }
    if (r == AVERROR_EOF) {
      m.finished = true;
      break;
    }
    if (r != AVERROR(EAGAIN)) throw Error(m.Where() + "decoding frame " + std::to_string(m.frames) + " failed: " + AvError(r));
    if (m.flushing) {  // EAGAIN after the flush packet should not happen; stop rather than spin
      m.finished = true;
      break;
    }
    // The decoder wants input: the next packet of our stream, or the flush packet at the end.
    while (true) {
      r = av_read_frame(m.format.get(), m.packet.get());
      if (r == AVERROR_EOF) {
        m.flushing = true;
        r = avcodec_send_packet(m.codec.get(), nullptr);
        break;
      }
      if (r < 0) throw Error(m.Where() + "reading after frame " + std::to_string(m.frames) + " failed: " + AvError(r));
      if (m.packet->stream_index != m.stream) {
        av_packet_unref(m.packet.get());
        continue;
      }
      r = avcodec_send_packet(m.codec.get(), m.packet.get());
      av_packet_unref(m.packet.get());
      break;
    }
    if (r < 0 && r != AVERROR_EOF) {
      throw Error(m.Where() + "decoding after frame " + std::to_string(m.frames) + " failed: " + AvError(r));
    }
  }
  return false;
}

int VideoReader::width() const { return impl_->width; }
int VideoReader::height() const { return impl_->height; }
int VideoReader::out_width() const { return impl_->out_width; }
int VideoReader::out_height() const { return impl_->out_height; }
double VideoReader::fps() const { return impl_->fps; }
const std::string& VideoReader::codec() const { return impl_->codec_name; }
std::int64_t VideoReader::frames_read() const { return impl_->frames; }
const std::string& VideoReader::path() const { return impl_->path; }

}  // namespace lcagent
