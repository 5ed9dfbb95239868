// MP4 video of RGB frames through FFmpeg (libavformat/libavcodec/libswscale), for viewing episodes.
//
// H.264 (libx264, yuv420p, CRF 18) when the local FFmpeg has it, else MPEG-4 Part 2 (FFmpeg's own
// "mpeg4" encoder, fixed quantiser 3). yuv420p halves the chroma resolution, so width and height
// must be even: tile/upscale camera frames (128x128, 256x128) first, odd sizes are rejected.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/image.h"

namespace lcagent {

// Which encoder a VideoWriter uses.
enum class VideoCodec {
  kAuto,   // libx264 if available and it opens, else mpeg4
  kH264,   // libx264 only (throws if missing)
  kMpeg4,  // FFmpeg's built-in MPEG-4 Part 2 encoder
};

// Streams frames into a video file; the container follows the extension (.mp4, .mkv, .avi; MP4
// when unknown). The file grows as PATH.tmp and is renamed to PATH once Close() (or the
// destructor) has written its trailer; a failure (a full disk) removes it, so PATH is only ever a
// complete video. Not thread-safe; one writer per file.
class VideoWriter {
 public:
  // Opens `path` for writing (overwriting) a width x height video at `fps` frames per second;
  // throws lcagent::Error naming the path on odd/non-positive sizes, fps < 1, a missing encoder
  // or an unwritable path.
  VideoWriter(const std::string& path, int width, int height, int fps, VideoCodec codec = VideoCodec::kAuto);
  // Finishes the file like Close(); never throws (a failure is reported on stderr).
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  // Takes over the other writer's file; the moved-from writer may only be destroyed.
  VideoWriter(VideoWriter&&) noexcept;
  // Closes this writer's file (as the destructor does), then takes over the other's.
  VideoWriter& operator=(VideoWriter&&) noexcept;

  // Encodes one frame (must be width x height); throws lcagent::Error on a size mismatch, after
  // Close(), or when encoding/writing fails (the writer is then closed without a trailer).
  void AddFrame(const RgbImage& frame);
  // Flushes the encoder, writes the container trailer and closes the file; idempotent. Throws
  // lcagent::Error naming the path if flushing or writing fails.
  void Close();

  // Encoder in use: "libx264" or "mpeg4".
  const std::string& encoder() const;
  // Frames accepted by AddFrame so far.
  std::int64_t frames() const;
  // Output path.
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lcagent
