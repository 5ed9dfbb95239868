// VideoReader against files written by VideoWriter: frames, size, rate and colours come back,
// frames are resized on request, and what is not a video is refused with a message naming it.
#include "io/video_reader.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace
}  // namespace lcagent
