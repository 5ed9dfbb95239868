// Reads the frames of a video file as RGB through FFmpeg (libavformat/libavcodec/libswscale),
// resized on the way when the caller needs another size (the VLM's input).
//
// Any container and codec the local FFmpeg can demux and decode; the first video stream is read.
// Frames come out in presentation order as the decoder emits them; the frame rate is the stream's
// average rate (0 when the container does not say).
//
// A video is outside input: its header may claim any frame size and frame count. VideoLimits
// bounds both before anything is decoded (and the count again while frames are read), so a
// crafted file costs an error, not gigabytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/image.h"

namespace lcagent {

// What a video may claim, checked when it is opened.
struct VideoLimits {
  // Pixels of one frame, of the video's own size and of the output size (4096 x 4096: 4K video
  // fits; a decoded frame then needs at most ~50 MB).
  std::int64_t max_pixels = std::int64_t{4096} * 4096;
  // Frames the reader delivers: the stream's declared count and its duration x rate are checked at
  // open, the frames read in Next (10,000: over 5 minutes at 30 fps, where a demonstration lasts
  // seconds; ReadDemonstrationVideo keeps every frame in memory).
  std::int64_t max_frames = 10000;
};

// A video held in memory (a buffer the caller keeps alive while the reader lives).
struct VideoBytes {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::string label;  // names the buffer in errors, as a path would
};

// Streams the frames of one video file. Not thread-safe.
class VideoReader {
 public:
  // Opens `path`. With out_width, out_height > 0 every frame is resized to that size (swscale's
  // area filter, right for shrinking), else frames keep the video's size. Throws lcagent::Error
  // naming the path when the file is missing, is not a video FFmpeg can read, has no video
  // stream, its decoder is missing, or it claims more than `limits` allow.
  explicit VideoReader(const std::string& path, int out_width = 0, int out_height = 0, const VideoLimits& limits = {});
  // The same reader on a video in memory (FFmpeg reads it through custom I/O): the same checks
  // and decoding, errors naming bytes.label.
  explicit VideoReader(const VideoBytes& bytes, int out_width = 0, int out_height = 0, const VideoLimits& limits = {});
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  // The next frame into `frame`; false at the end of the video. Throws lcagent::Error naming the
  // path and frame index when decoding fails or the video has more than limits.max_frames frames.
  bool Next(RgbImage& frame);

  // The video's own frame size.
  int width() const;
  int height() const;
  // The size frames are delivered in.
  int out_width() const;
  int out_height() const;
  // Frames per second (the stream's average rate; 0 when unknown).
  double fps() const;
  // Decoder name, e.g. "h264".
  const std::string& codec() const;
  // Frames delivered so far.
  std::int64_t frames_read() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lcagent
