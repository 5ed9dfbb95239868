// Reads the frames of a video file as RGB through FFmpeg (libavformat/libavcodec/libswscale),
// resized on the way when the caller needs another size (the VLM's input).
//
// Any container and codec the local FFmpeg can demux and decode; the first video stream is read.
// Frames come out in presentation order as the decoder emits them; the frame rate is the stream's
// average rate (0 when the container does not say).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/image.h"

namespace lcagent {

// Streams the frames of one video file. Not thread-safe.
class VideoReader {
 public:
  // Opens `path`. With out_width, out_height > 0 every frame is resized to that size (swscale's
  // area filter, right for shrinking), else frames keep the video's size. Throws lcagent::Error
  // naming the path when the file is missing, is not a video FFmpeg can read, has no video
  // stream, or its decoder is missing.
  explicit VideoReader(const std::string& path, int out_width = 0, int out_height = 0);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  // The next frame into `frame`; false at the end of the video. Throws lcagent::Error naming the
  // path and frame index when decoding fails.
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
