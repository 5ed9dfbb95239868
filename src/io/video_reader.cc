#include "io/video_reader.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/mem.h>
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

// A video in memory as FFmpeg's custom I/O reads it: a cursor over the caller's bytes.
struct MemoryInput {
  const std::uint8_t* data = nullptr;
  std::int64_t size = 0, pos = 0;

  static int Read(void* opaque, std::uint8_t* buf, int n) {
    auto* m = static_cast<MemoryInput*>(opaque);
    const std::int64_t left = m->size - m->pos;
    if (left <= 0) return AVERROR_EOF;
    const int k = static_cast<int>(std::min<std::int64_t>(n, left));
    std::memcpy(buf, m->data + m->pos, static_cast<std::size_t>(k));
    m->pos += k;
    return k;
  }
  static std::int64_t Seek(void* opaque, std::int64_t offset, int whence) {
    auto* m = static_cast<MemoryInput*>(opaque);
    if (whence & AVSEEK_SIZE) return m->size;
    std::int64_t to = 0;
    switch (whence & ~AVSEEK_FORCE) {
      case SEEK_SET: to = offset; break;
      case SEEK_CUR: to = m->pos + offset; break;
      case SEEK_END: to = m->size + offset; break;
      default: return AVERROR(EINVAL);
    }
    if (to < 0 || to > m->size) return AVERROR(EINVAL);
    m->pos = to;
    return to;
  }
};

// The custom I/O context and its buffer (FFmpeg may have replaced the buffer it was given).
struct AvioDeleter {
  void operator()(AVIOContext* c) const {
    av_freep(&c->buffer);
    avio_context_free(&c);
  }
};

// The frames a stream's header announces: its frame count, else its duration times its rate
// (-1 when it says neither). Computed in double: a crafted header's numbers may be anything.
double AnnouncedFrames(const AVFormatContext* format, const AVStream* st, double fps) {
  if (st->nb_frames > 0) return static_cast<double>(st->nb_frames);
  if (fps <= 0) return -1;
  if (st->duration > 0 && st->time_base.num > 0 && st->time_base.den > 0) return st->duration * av_q2d(st->time_base) * fps;
  if (format->duration > 0) return format->duration / static_cast<double>(AV_TIME_BASE) * fps;
  return -1;
}

std::string PixelsText(std::int64_t w, std::int64_t h) { return std::to_string(w) + " x " + std::to_string(h); }

}  // namespace

struct VideoReader::Impl {
  std::string path, codec_name;
  int width = 0, height = 0, out_width = 0, out_height = 0;
  double fps = 0;
  std::int64_t frames = 0;
  int stream = -1;
  bool flushing = false, finished = false;
  VideoLimits limits;
  // Declaration order = reverse destruction order: the demuxer (and file) goes after the decoder,
  // and the memory input after the demuxer that reads it (avformat_close_input leaves custom I/O).
  MemoryInput memory;
  std::unique_ptr<AVIOContext, AvioDeleter> avio;
  std::unique_ptr<AVFormatContext, InputDeleter> format;
  ffmpeg::CodecContextPtr codec;
  ffmpeg::FramePtr frame;
  ffmpeg::PacketPtr packet;
  SwsContext* sws = nullptr;  // sws_getCachedContext may replace it; freed with the reader

  ~Impl() { sws_freeContext(sws); }

  std::string Where() const { return "video '" + path + "': "; }

  // Opens the demuxer on `url`, or on `avio` when it is set; then the stream, the decoder and the
  // checks every video gets, wherever its bytes come from.
  void Open(const char* url, int want_width, int want_height);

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

// The largest single allocation FFmpeg may make while a video is read: a decoded frame at the
// pixel limit with 16 bytes a pixel (16-bit RGBA planes and their padding). A demuxer trusts sizes
// in the file's header: a 1.5 KiB AVI claiming a huge index asked av_malloc for 1.6 GB (found by
// fuzzing). av_max_alloc is FFmpeg's process-wide bound; lcagent's other FFmpeg user, the video
// writer, allocates frames of a few hundred kilobytes.
namespace {
std::size_t MaxFfmpegAllocation(const VideoLimits& limits) {
  return static_cast<std::size_t>(std::max<std::int64_t>(std::int64_t{64} << 20, limits.max_pixels * 16));
}
}  // namespace

void VideoReader::Impl::Open(const char* url, int want_width, int want_height) {
  Impl& m = *this;
  av_max_alloc(MaxFfmpegAllocation(m.limits));
  ffmpeg::RouteLogsToSpdlog();
  AVFormatContext* raw = nullptr;
  if (m.avio) {
    raw = avformat_alloc_context();
    if (!raw) throw Error(m.Where() + "out of memory allocating the demuxer");
    raw->pb = m.avio.get();
  }
  int r = avformat_open_input(&raw, url, nullptr, nullptr);  // frees `raw` itself on failure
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
  // The decoder refuses, before allocating, any frame above the limit: a stream may change its
  // size after the header, so the check at open below is not enough on its own.
  m.codec->max_pixels = m.limits.max_pixels;
  m.width = m.codec->width;
  m.height = m.codec->height;
  if (m.width <= 0 || m.height <= 0) throw Error(m.Where() + "its video stream has no frame size");
  const std::string most = " (at most " + std::to_string(m.limits.max_pixels) + " pixels a frame, e.g. 4096 x 4096)";
  if (std::int64_t{m.width} * m.height > m.limits.max_pixels) {
    throw Error(m.Where() + "frames of " + PixelsText(m.width, m.height) + " pixels, more than a video may have" + most +
                "; scale it down first, e.g. ffmpeg -i IN -vf scale=1280:-2 OUT");
  }
  m.out_width = want_width > 0 ? want_width : m.width;
  m.out_height = want_height > 0 ? want_height : m.height;
  if (std::int64_t{m.out_width} * m.out_height > m.limits.max_pixels) {
    throw Error(m.Where() + "cannot deliver frames of " + PixelsText(m.out_width, m.out_height) + " pixels" + most);
  }
  const AVRational rate = st->avg_frame_rate.num > 0 ? st->avg_frame_rate : st->r_frame_rate;
  m.fps = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 0.0;
  const double announced = AnnouncedFrames(m.format.get(), st, m.fps);
  if (announced > static_cast<double>(m.limits.max_frames)) {
    char count[32];
    std::snprintf(count, sizeof count, "%.0f", announced);
    throw Error(m.Where() + "announces " + count + " frames, more than the " + std::to_string(m.limits.max_frames) +
                " a video may have (a demonstration lasts seconds); cut it, e.g. ffmpeg -i IN -frames:v " +
                std::to_string(m.limits.max_frames) + " OUT");
  }
  r = avcodec_open2(m.codec.get(), decoder, nullptr);
  if (r < 0) throw Error(m.Where() + "cannot open the " + decoder->name + " decoder: " + AvError(r));
  m.codec_name = decoder->name;
  m.frame.reset(av_frame_alloc());
  m.packet.reset(av_packet_alloc());
  if (!m.frame || !m.packet) throw Error(m.Where() + "out of memory allocating frame/packet");
}

VideoReader::VideoReader(const std::string& path, int out_width, int out_height, const VideoLimits& limits)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.limits = limits;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(m.Where() + "no such file");
  if (std::filesystem::file_size(path, ec) == 0) throw Error(m.Where() + "the file is empty, not a video");
  m.Open(path.c_str(), out_width, out_height);
}

VideoReader::VideoReader(const VideoBytes& bytes, int out_width, int out_height, const VideoLimits& limits)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = bytes.label;
  m.limits = limits;
  if (bytes.size == 0 || bytes.data == nullptr) throw Error(m.Where() + "empty, not a video");
  m.memory = MemoryInput{bytes.data, static_cast<std::int64_t>(bytes.size), 0};
  constexpr int kBufferBytes = 1 << 16;
  auto* buffer = static_cast<std::uint8_t*>(av_malloc(kBufferBytes));
  if (!buffer) throw Error(m.Where() + "out of memory allocating the input buffer");
  m.avio.reset(avio_alloc_context(buffer, kBufferBytes, /*write_flag=*/0, &m.memory, MemoryInput::Read, nullptr,
                                  MemoryInput::Seek));
  if (!m.avio) {
    av_free(buffer);
    throw Error(m.Where() + "out of memory allocating the input");
  }
  m.Open(nullptr, out_width, out_height);
}

VideoReader::~VideoReader() = default;

bool VideoReader::Next(RgbImage& out) {
  Impl& m = *impl_;
  while (!m.finished) {
    int r = avcodec_receive_frame(m.codec.get(), m.frame.get());
    if (r == 0) {
      if (m.frames >= m.limits.max_frames) {
        throw Error(m.Where() + "has more than " + std::to_string(m.limits.max_frames) +
                    " frames, the most a video may have (a demonstration lasts seconds); cut it, e.g. ffmpeg -i IN "
                    "-frames:v " + std::to_string(m.limits.max_frames) + " OUT");
      }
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
