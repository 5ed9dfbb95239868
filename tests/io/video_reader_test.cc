// VideoReader against files written by VideoWriter: frames, size, rate and colours come back,
// frames are resized on request, and what is not a video is refused with a message naming it.
#include "io/video_reader.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <stb_image_write.h>

extern "C" {
#include <libavutil/mem.h>
}

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "error_of.h"
#include "temp_dir.h"
#include "io/video_writer.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;

class VideoReaderTest : public ::testing::Test {
 protected:
  // A video whose frame i is a flat colour: left half red-ish, right half (i * 20) blue.
  std::string Write(const std::string& name, int w, int h, int fps, int frames) {
    const std::string path = (dir_ / name).string();
    VideoWriter writer(path, w, h, fps);
    for (int i = 0; i < frames; ++i) writer.AddFrame(Frame(w, h, i));
    writer.Close();
    return path;
  }
  static RgbImage Frame(int w, int h, int i) {
    RgbImage f(w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        uint8_t* p = f.at(x, y);
        if (x < w / 2) p[0] = 200, p[1] = 40, p[2] = 40;
        else p[0] = 30, p[1] = 30, p[2] = static_cast<uint8_t>(40 + 20 * i);
      }
    }
    return f;
  }

  const lcagent::testing::TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

TEST_F(VideoReaderTest, ReadsBackEveryFrameWithItsSizeRateAndColours) {
  const std::string path = Write("a.mp4", 64, 32, 15, 8);
  VideoReader reader(path);
  EXPECT_EQ(reader.width(), 64);
  EXPECT_EQ(reader.height(), 32);
  EXPECT_EQ(reader.out_width(), 64);
  EXPECT_NEAR(reader.fps(), 15.0, 1e-6);
  RgbImage f;
  int n = 0;
  while (reader.Next(f)) {
    ASSERT_EQ(f.width, 64);
    ASSERT_EQ(f.height, 32);
    const uint8_t* left = f.at(8, 16);
    const uint8_t* right = f.at(56, 16);
    EXPECT_NEAR(left[0], 200, 12) << "frame " << n;
    EXPECT_NEAR(left[1], 40, 12) << "frame " << n;
    EXPECT_NEAR(right[2], 40 + 20 * n, 12) << "frame " << n;  // frames come in order
    ++n;
  }
  EXPECT_EQ(n, 8);
  EXPECT_EQ(reader.frames_read(), 8);
  EXPECT_FALSE(reader.Next(f));  // stays at the end
}

TEST_F(VideoReaderTest, ResizesFramesWhenAsked) {
  const std::string path = Write("b.mp4", 128, 64, 30, 3);
  VideoReader reader(path, 32, 16);
  EXPECT_EQ(reader.width(), 128);
  EXPECT_EQ(reader.out_width(), 32);
  RgbImage f;
  ASSERT_TRUE(reader.Next(f));
  EXPECT_EQ(f.width, 32);
  EXPECT_EQ(f.height, 16);
  EXPECT_NEAR(f.at(4, 8)[0], 200, 12);
  EXPECT_NEAR(f.at(28, 8)[2], 40, 12);
}

TEST_F(VideoReaderTest, AVideoWithoutFramesReadsAsNone) {
  const std::string path = Write("empty.mp4", 64, 32, 30, 0);
  // An MP4 with a header and no frame either opens and yields nothing or is refused: never a frame.
  try {
    VideoReader reader(path);
    RgbImage f;
    EXPECT_FALSE(reader.Next(f));
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(path));
  }
}

TEST_F(VideoReaderTest, RefusesWhatIsNotAVideo) {
  const std::string text = (dir_ / "notes.mp4").string();
  std::ofstream(text) << "these are notes, not a video\n";
  EXPECT_THAT(ErrorOf([&] { VideoReader r(text); }), HasSubstr("not a video"));
  const std::string empty = (dir_ / "empty.bin").string();
  std::ofstream{empty};
  EXPECT_THAT(ErrorOf([&] { VideoReader r(empty); }), HasSubstr("empty, not a video"));
  const std::string noise = (dir_ / "noise.mp4").string();
  {
    std::ofstream out(noise, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>((i * 7919) % 251));
  }
  EXPECT_THAT(ErrorOf([&] { VideoReader r(noise); }), HasSubstr(noise));
  EXPECT_THAT(ErrorOf([&] { VideoReader r((dir_ / "missing.mp4").string()); }), HasSubstr("no such file"));
}

// The memory constructor (FFmpeg's custom I/O on the caller's bytes) reads what the file
// constructor reads: the same size, rate, frame count and pixels.
TEST_F(VideoReaderTest, ReadsAVideoInMemoryAsItsFile) {
  const std::string path = Write("m.mp4", 64, 32, 15, 5);
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  VideoReader file(path), memory(VideoBytes{bytes.data(), bytes.size(), "m.mp4 in memory"});
  EXPECT_EQ(memory.width(), 64);
  EXPECT_EQ(memory.height(), 32);
  EXPECT_NEAR(memory.fps(), file.fps(), 1e-9);
  EXPECT_EQ(memory.codec(), file.codec());
  RgbImage a, b;
  int n = 0;
  while (file.Next(a)) {
    ASSERT_TRUE(memory.Next(b)) << "frame " << n;
    EXPECT_EQ(a.pixels, b.pixels) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 5);
  EXPECT_FALSE(memory.Next(b));
  EXPECT_THAT(ErrorOf([] { VideoReader r(VideoBytes{nullptr, 0, "nothing"}); }), HasSubstr("video 'nothing': empty"));
}

// A video cut short (a download or a copy that stopped half-way): MP4 keeps its index at the
// end, so the first half is refused at open; either way an lcagent::Error naming the file, never
// a crash or a frame of garbage past the cut.
TEST_F(VideoReaderTest, ATruncatedMp4IsAnErrorNamingTheFile) {
  const std::string path = Write("cut.mp4", 64, 32, 15, 12);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  ::testing::internal::CaptureStderr();
  const std::string msg = ErrorOf([&] {
    VideoReader reader(path);
    RgbImage f;
    while (reader.Next(f)) {
    }
  });
  const std::string stderr_text = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(msg, HasSubstr("video '" + path + "'"));
  // FFmpeg's own lines ("[mov,mp4,... @ 0x...] moov atom not found") go to the debug log, not stderr.
  EXPECT_EQ(stderr_text.find(" @ 0x"), std::string::npos) << stderr_text;
}

// A header may claim any frame size. A YUV4MPEG2 file is a text header ("W10000 H10000") and raw
// frames, so a few bytes claim 10^8 pixels a frame (300 MB as RGB, more for the decoder): refused
// when opened, before the decoder allocates a frame, with the size and the fix in the message.
// 100000 x 100000 is past FFmpeg's own bound and refused by its demuxer: an error naming the
// file either way.
TEST_F(VideoReaderTest, AVideoClaimingAbsurdDimensionsIsRefusedBeforeDecoding) {
  for (const int side : {10000, 100000}) {
    const std::string path = (dir_ / ("huge" + std::to_string(side) + ".y4m")).string();
    std::ofstream(path, std::ios::binary) << "YUV4MPEG2 W" << side << " H" << side << " F30:1 Ip A1:1 C420jpeg\nFRAME\n"
                                          << std::string(64, '\x80');
    const std::string msg = ErrorOf([&] { VideoReader r(path); });
    EXPECT_THAT(msg, HasSubstr("video '" + path + "'"));
    if (side == 10000) {
      EXPECT_THAT(msg, HasSubstr("frames of 10000 x 10000 pixels"));
      EXPECT_THAT(msg, HasSubstr("scale it down"));
    }
  }
}

// An AVI of 1.5 KiB whose header claims a huge index made FFmpeg's demuxer ask for 1.6 GB (found
// by fuzzing: tests/fuzz/regressions/). While lcagent reads videos FFmpeg's allocations are
// bounded (av_max_alloc), so the file is refused with an error naming it, and an allocation of
// 1 GiB fails instead of being made.
TEST_F(VideoReaderTest, AHeaderClaimingAHugeIndexIsRefusedAndFfmpegsAllocationsAreBounded) {
  const std::string path = std::string(LCAGENT_FIXTURE_DIR) + "/../fuzz/regressions/video/avi_huge_index.avi";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  EXPECT_THAT(ErrorOf([&] { VideoReader r(path); }), HasSubstr("video '" + path + "'"));
  void* big = av_malloc(std::size_t{1} << 30);
  EXPECT_EQ(big, nullptr) << "FFmpeg made a 1 GiB allocation while videos are read";
  av_free(big);
}

// The frame count is bounded too: a video announcing more frames than VideoLimits allows is
// refused when opened, before any frame is decoded; one that announces no count (a stream of
// concatenated JPEGs) is stopped at the first frame over the limit.
TEST_F(VideoReaderTest, AVideoWithMoreFramesThanTheLimitIsRefused) {
  VideoLimits limits;
  limits.max_frames = 5;
  const std::string mp4 = Write("long.mp4", 32, 16, 10, 8);
  EXPECT_THAT(ErrorOf([&] { VideoReader r(mp4, 0, 0, limits); }), HasSubstr("announces 8 frames, more than the 5"));
  const std::string pipe = (dir_ / "frames.mjpeg").string();
  {
    std::ofstream out(pipe, std::ios::binary);
    for (int i = 0; i < 8; ++i) {
      const RgbImage frame = Frame(16, 8, i);
      stbi_write_jpg_to_func(
          [](void* s, void* data, int n) { static_cast<std::ofstream*>(s)->write(static_cast<const char*>(data), n); },
          &out, frame.width, frame.height, 3, frame.pixels.data(), 90);
    }
  }
  VideoReader reader(pipe, 0, 0, limits);
  RgbImage f;
  int frames = 0;
  const std::string stopped = ErrorOf([&] {
    while (reader.Next(f)) ++frames;
  });
  EXPECT_EQ(frames, 5);
  EXPECT_THAT(stopped, HasSubstr("has more than 5 frames"));
}

}  // namespace
}  // namespace lcagent
