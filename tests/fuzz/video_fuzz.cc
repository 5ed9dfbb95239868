// Fuzz target: a demonstration video through VideoReader (io/video_reader.h) on a memory buffer
// (FFmpeg's custom I/O): probing, demuxing, decoding and conversion of every frame, resized as
// ReadDemonstrationVideo asks (two views side by side), within VideoLimits' bounds.
#include <cstdint>

extern "C" {
#include <libavutil/log.h>
}

#include "fuzz_common.h"
#include "io/video_reader.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  av_log_set_level(AV_LOG_QUIET);  // FFmpeg's warnings about broken input would flood the log
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  return fuzz::Refusing([&] {
    VideoReader reader(VideoBytes{data, size, "fuzz input"}, 64, 32);
    RgbImage frame;
    while (reader.Next(frame)) {
      fuzz::Check(frame.width == 64 && frame.height == 32 && frame.pixels.size() == 64u * 32u * 3u,
                  "frames come in the asked size");
    }
  });
}
