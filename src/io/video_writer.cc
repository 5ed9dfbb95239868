#include "io/video_writer.h"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "core/error.h"
#include "io/ffmpeg_handles.h"
#include "io/image_ops.h"

namespace lcagent {
namespace {

using ffmpeg::AvError;
using ffmpeg::CodecContextPtr;
using ffmpeg::FrameDeleter;
using ffmpeg::PacketDeleter;

struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
// Closes the output file (if opened) and frees the muxer with its streams.
struct FormatContextDeleter {
  void operator()(AVFormatContext* f) const {
    if (f->pb != nullptr && !(f->oformat->flags & AVFMT_NOFILE)) avio_closep(&f->pb);
    avformat_free_context(f);
  }
};

}  // namespace

struct VideoWriter::Impl {
  std::string path;
  std::string tmp;  // path + ".tmp": the file grows here and is renamed to `path` once complete
  bool published = false;
  int width = 0;
  int height = 0;
  int fps = 0;
  std::string encoder;
  std::int64_t frames = 0;
  bool closed = false;
  // Declaration order = reverse destruction order: the muxer (and file) goes last.
  std::unique_ptr<AVFormatContext, FormatContextDeleter> format;
  AVStream* stream = nullptr;  // owned by `format`
  CodecContextPtr codec;
  std::unique_ptr<AVFrame, FrameDeleter> frame;
  std::unique_ptr<AVPacket, PacketDeleter> packet;
  std::unique_ptr<SwsContext, SwsDeleter> sws;

  std::string Where() const { return "VideoWriter '" + path + "': "; }

  // Frees everything without writing a trailer (after a failure, or once the trailer is written).
  void Release() {
    closed = true;
    sws.reset();
    packet.reset();
    frame.reset();
    codec.reset();
    stream = nullptr;
    format.reset();
  }

  // Release() and remove the unfinished file: a failed video leaves nothing under its name.
  void Abandon() {
    Release();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  }
  // A writer that never finished (its constructor threw) leaves no file either.
  ~Impl() {
    if (!published && !tmp.empty()) Abandon();
  }

  // Opens encoder `name` configured for this video, or returns null and sets `why`.
  CodecContextPtr OpenEncoder(const char* name, std::string* why) const {
    const AVCodec* c = avcodec_find_encoder_by_name(name);
    if (c == nullptr) {
      *why = std::string(name) + " is not in this FFmpeg build";
      return nullptr;
    }
    CodecContextPtr ctx(avcodec_alloc_context3(c));
    if (!ctx) throw Error(Where() + "out of memory allocating the " + name + " encoder");
    ctx->width = width;
    ctx->height = height;
    ctx->time_base = AVRational{1, fps};
    ctx->framerate = AVRational{fps, 1};
    ctx->pix_fmt = AV_PIX_FMT_YUV420P;
    ctx->gop_size = 2 * fps;  // a keyframe every 2 s keeps seeking cheap in short clips
    // swscale's RGB -> YUV default is BT.601 limited range: tag it so players convert back the same way.
    ctx->color_range = AVCOL_RANGE_MPEG;
    ctx->colorspace = AVCOL_SPC_SMPTE170M;
    ctx->color_primaries = AVCOL_PRI_SMPTE170M;
    ctx->color_trc = AVCOL_TRC_SMPTE170M;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) ctx->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    ctx->thread_count = 1;  // tiny frames: threads add latency, and actor threads share the cores
    // Demote this encoder's messages one level (info -> verbose, warning -> info): the wrapper
    // prints x264's option string at info level for every MP4 otherwise. Per context, unlike av_log_set_level.
    ctx->log_level_offset = AV_LOG_VERBOSE - AV_LOG_INFO;
    AVDictionary* opts = nullptr;
    if (std::string(name) == "libx264") {
      av_dict_set(&opts, "preset", "fast", 0);
      av_dict_set(&opts, "crf", "18", 0);  // visually lossless for renders with flat colours
      av_dict_set(&opts, "x264-params", "log=-1", 0);  // x264's banner and stats are noise here
    } else {
      ctx->flags |= AV_CODEC_FLAG_QSCALE;
      ctx->global_quality = FF_QP2LAMBDA * 3;  // fixed quantiser 3: near-transparent
    }
    const int r = avcodec_open2(ctx.get(), c, &opts);
    av_dict_free(&opts);
    if (r < 0) {
      *why = std::string(name) + " failed to open: " + AvError(r);
      return nullptr;
    }
    return ctx;
  }

  // Sends the encoder's pending packets to the muxer.
  void Drain() {
    while (true) {
      int r = avcodec_receive_packet(codec.get(), packet.get());
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      if (r < 0) throw Error(Where() + "encoding failed: " + AvError(r));
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      r = av_interleaved_write_frame(format.get(), packet.get());  // takes the packet's reference
      if (r < 0) throw Error(Where() + "writing a packet failed: " + AvError(r));
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, int fps, VideoCodec codec)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.tmp = path + ".tmp";
  m.width = width;
  m.height = height;
  m.fps = fps;
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    throw Error(m.Where() + "width and height must be positive and even for yuv420p video, got " +
                std::to_string(width) + "x" + std::to_string(height) +
                " (pad the frames, or Upscale them by 2)");
  }
  if (fps < 1) throw Error(m.Where() + "fps must be >= 1, got " + std::to_string(fps));

  ffmpeg::RouteLogsToSpdlog();
  AVFormatContext* raw = nullptr;
  int r = avformat_alloc_output_context2(&raw, nullptr, nullptr, path.c_str());
  if (r < 0 || raw == nullptr) r = avformat_alloc_output_context2(&raw, nullptr, "mp4", path.c_str());
  if (r < 0 || raw == nullptr) throw Error(m.Where() + "cannot create an MP4 muxer: " + AvError(r));
  m.format.reset(raw);

  std::vector<const char*> candidates;
  if (codec != VideoCodec::kMpeg4) candidates.push_back("libx264");
  if (codec != VideoCodec::kH264) candidates.push_back("mpeg4");
  std::string why;
  for (const char* name : candidates) {
    std::string reason;
    m.codec = m.OpenEncoder(name, &reason);
    if (m.codec) {
      m.encoder = name;
      break;
    }
    why += (why.empty() ? "" : "; ") + reason;
  }
  if (!m.codec) throw Error(m.Where() + "no usable video encoder (" + why + ")");

  m.stream = avformat_new_stream(m.format.get(), nullptr);
  if (m.stream == nullptr) throw Error(m.Where() + "cannot add a video stream");
  m.stream->time_base = m.codec->time_base;  // a hint: the muxer may pick its own in write_header
  m.stream->avg_frame_rate = m.codec->framerate;
  r = avcodec_parameters_from_context(m.stream->codecpar, m.codec.get());
  if (r < 0) throw Error(m.Where() + "cannot copy codec parameters: " + AvError(r));

  if (!(m.format->oformat->flags & AVFMT_NOFILE)) {
    // The muxer was chosen by the final name's extension; the bytes go to the temporary name.
    r = avio_open(&m.format->pb, m.tmp.c_str(), AVIO_FLAG_WRITE);
    if (r < 0) {
      const std::filesystem::path parent = std::filesystem::path(path).parent_path();
      std::error_code ec;
      const std::string reason = !parent.empty() && !std::filesystem::is_directory(parent, ec)
                                     ? "directory '" + parent.string() + "' does not exist (create it first)"
                                     : AvError(r);
      throw Error(m.Where() + "cannot open for writing: " + reason);
    }
  }
  r = avformat_write_header(m.format.get(), nullptr);
  if (r < 0) throw Error(m.Where() + "cannot write the container header: " + AvError(r));

  m.frame.reset(av_frame_alloc());
  m.packet.reset(av_packet_alloc());
  if (!m.frame || !m.packet) throw Error(m.Where() + "out of memory allocating frame/packet");
  m.frame->format = AV_PIX_FMT_YUV420P;
  m.frame->width = width;
  m.frame->height = height;
  r = av_frame_get_buffer(m.frame.get(), 0);
  if (r < 0) throw Error(m.Where() + "cannot allocate a frame buffer: " + AvError(r));
  m.sws.reset(sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                             SWS_BILINEAR | SWS_ACCURATE_RND, nullptr, nullptr, nullptr));
  if (!m.sws) throw Error(m.Where() + "cannot create the RGB -> YUV converter");
}

VideoWriter::~VideoWriter() {
  if (!impl_) return;
  try {
    Close();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());  // a destructor cannot throw: the failed final write is reported
  }
}

VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept {
  if (this != &other) {
    if (impl_) {
      try {
        Close();
      } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
      }
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

void VideoWriter::AddFrame(const RgbImage& frame) {
  if (!impl_) throw Error("VideoWriter: AddFrame on a moved-from writer");
  Impl& m = *impl_;
  if (m.closed) throw Error(m.Where() + "AddFrame after Close");
  CheckImage(frame, m.Where() + "frame " + std::to_string(m.frames));
  if (frame.width != m.width || frame.height != m.height) {
    throw Error(m.Where() + "frame " + std::to_string(m.frames) + " is " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + ", the video is " + std::to_string(m.width) + "x" +
                std::to_string(m.height));
  }
  try {
    int r = av_frame_make_writable(m.frame.get());  // the encoder may still hold the previous buffer
    if (r < 0) throw Error(m.Where() + "cannot make the frame writable: " + AvError(r));
    const uint8_t* src[1] = {frame.pixels.data()};
    const int src_stride[1] = {frame.width * 3};
    sws_scale(m.sws.get(), src, src_stride, 0, frame.height, m.frame->data, m.frame->linesize);
    m.frame->pts = m.frames;
    r = avcodec_send_frame(m.codec.get(), m.frame.get());
    if (r < 0) throw Error(m.Where() + "encoding frame " + std::to_string(m.frames) + " failed: " + AvError(r));
    m.Drain();
  } catch (...) {
    m.Abandon();
    throw;
  }
  ++m.frames;
}

void VideoWriter::Close() {
  if (!impl_ || impl_->closed) return;
  Impl& m = *impl_;
  try {
    int r = avcodec_send_frame(m.codec.get(), nullptr);  // enter draining mode
    if (r < 0) throw Error(m.Where() + "flushing the encoder failed: " + AvError(r));
    m.Drain();
    r = av_write_trailer(m.format.get());
    if (r < 0) throw Error(m.Where() + "writing the trailer failed: " + AvError(r));
    if (!(m.format->oformat->flags & AVFMT_NOFILE)) {
      r = avio_closep(&m.format->pb);
      if (r < 0) throw Error(m.Where() + "closing the file failed: " + AvError(r));
    }
    m.Release();
    std::error_code ec;
    std::filesystem::rename(m.tmp, m.path, ec);
    if (ec) throw Error(m.Where() + "cannot rename '" + m.tmp + "' into place: " + ec.message());
    m.published = true;
  } catch (...) {
    m.Abandon();
    throw;
  }
}

const std::string& VideoWriter::encoder() const {
  if (!impl_) throw Error("VideoWriter: encoder() on a moved-from writer");
  return impl_->encoder;
}

std::int64_t VideoWriter::frames() const { return impl_ ? impl_->frames : 0; }

const std::string& VideoWriter::path() const {
  if (!impl_) throw Error("VideoWriter: path() on a moved-from writer");
  return impl_->path;
}

}  // namespace lcagent
