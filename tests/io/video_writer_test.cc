#include "io/video_writer.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include "core/error.h"
#include "error_of.h"
#include "file_size_limit.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;

// What the test decoder read back from a video file.
struct Decoded {
  int width = 0;
  int height = 0;
  AVRational frame_rate{0, 1};
  std::string codec;
  std::vector<std::array<int, 3>> centres;  // RGB of the centre pixel of each decoded frame
};

// Decodes every frame of the first video stream with libavformat/libavcodec and converts it back
// to RGB, independently of VideoWriter's code; fails the test on any FFmpeg error.
Decoded Decode(const std::string& path) {
  Decoded out;
  AVFormatContext* fmt_raw = nullptr;
  if (avformat_open_input(&fmt_raw, path.c_str(), nullptr, nullptr) < 0) {
    ADD_FAILURE() << "cannot open " << path;
    return out;
  }
  std::unique_ptr<AVFormatContext*, void (*)(AVFormatContext**)> fmt(&fmt_raw, avformat_close_input);
  EXPECT_GE(avformat_find_stream_info(fmt_raw, nullptr), 0);
  const AVCodec* dec = nullptr;
  const int si = av_find_best_stream(fmt_raw, AVMEDIA_TYPE_VIDEO, -1, -1, &dec, 0);
  if (si < 0 || dec == nullptr) {
    ADD_FAILURE() << "no video stream in " << path;
    return out;
  }
  const AVStream* st = fmt_raw->streams[si];
  out.frame_rate = st->avg_frame_rate;
  out.codec = avcodec_get_name(st->codecpar->codec_id);
  AVCodecContext* ctx_raw = avcodec_alloc_context3(dec);
  std::unique_ptr<AVCodecContext*, void (*)(AVCodecContext**)> ctx(&ctx_raw, avcodec_free_context);
  avcodec_parameters_to_context(ctx_raw, st->codecpar);
  EXPECT_EQ(avcodec_open2(ctx_raw, dec, nullptr), 0);
  AVFrame* frame_raw = av_frame_alloc();
  std::unique_ptr<AVFrame*, void (*)(AVFrame**)> frame(&frame_raw, av_frame_free);
  AVPacket* pkt_raw = av_packet_alloc();
  std::unique_ptr<AVPacket*, void (*)(AVPacket**)> pkt(&pkt_raw, av_packet_free);
  SwsContext* sws = nullptr;

  auto receive = [&] {
    while (avcodec_receive_frame(ctx_raw, frame_raw) == 0) {
      out.width = frame_raw->width;
      out.height = frame_raw->height;
      sws = sws_getCachedContext(sws, frame_raw->width, frame_raw->height,
                                 static_cast<AVPixelFormat>(frame_raw->format), frame_raw->width,
                                 frame_raw->height, AV_PIX_FMT_RGB24, SWS_BILINEAR, nullptr, nullptr, nullptr);
      std::vector<uint8_t> rgb(static_cast<size_t>(frame_raw->width) * frame_raw->height * 3);
      uint8_t* dst[1] = {rgb.data()};
      const int dst_stride[1] = {frame_raw->width * 3};
      sws_scale(sws, frame_raw->data, frame_raw->linesize, 0, frame_raw->height, dst, dst_stride);
      const size_t c = (static_cast<size_t>(frame_raw->height / 2) * frame_raw->width + frame_raw->width / 2) * 3;
      out.centres.push_back({rgb[c], rgb[c + 1], rgb[c + 2]});
    }
  };
  while (av_read_frame(fmt_raw, pkt_raw) >= 0) {
    if (pkt_raw->stream_index == si) {
      EXPECT_EQ(avcodec_send_packet(ctx_raw, pkt_raw), 0);
    }
    av_packet_unref(pkt_raw);
    receive();
  }
  avcodec_send_packet(ctx_raw, nullptr);  // flush delayed (B-)frames
  receive();
  sws_freeContext(sws);
  return out;
}

RgbImage Solid(int w, int h, uint8_t r, uint8_t g, uint8_t b) {
  RgbImage img(w, h);
  for (size_t i = 0; i < img.pixels.size(); i += 3) {
    img.pixels[i] = r;
    img.pixels[i + 1] = g;
    img.pixels[i + 2] = b;
  }
  return img;
}

using lcagent::testing::ErrorOf;

class VideoWriterTest : public ::testing::TestWithParam<VideoCodec> {
 protected:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  const lcagent::testing::TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

constexpr int kTolerance = 6;  // measured <= 2 levels off for both encoders (yuv420p rounding + coding)

void ExpectNear(const std::array<int, 3>& got, const std::array<int, 3>& want, int frame) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], kTolerance) << "frame " << frame << " channel " << c;
}

TEST_P(VideoWriterTest, ClipDecodesWithFrameCountSizeRateAndColours) {
  const std::string path = Path("clip.mp4");
  std::string encoder;
  {
    VideoWriter w(path, 256, 128, 10, GetParam());
    encoder = w.encoder();
    for (int i = 0; i < 6; ++i) w.AddFrame(Solid(256, 128, 200, 30, 40));
    for (int i = 0; i < 6; ++i) w.AddFrame(Solid(256, 128, 20, 60, 210));
    EXPECT_EQ(w.frames(), 12);
    w.Close();
  }
  std::printf("[ encoder  ] %s\n", encoder.c_str());
  if (GetParam() == VideoCodec::kMpeg4) {
    EXPECT_EQ(encoder, "mpeg4");
  }
  EXPECT_THAT(encoder, AnyOf("libx264", "mpeg4"));
  const Decoded d = Decode(path);
  EXPECT_EQ(d.codec, encoder == "libx264" ? "h264" : "mpeg4");
  EXPECT_EQ(d.width, 256);
  EXPECT_EQ(d.height, 128);
  EXPECT_EQ(d.frame_rate.num, 10 * d.frame_rate.den);
  ASSERT_EQ(d.centres.size(), 12u);
  ExpectNear(d.centres[0], {200, 30, 40}, 0);
  ExpectNear(d.centres[5], {200, 30, 40}, 5);
  ExpectNear(d.centres[6], {20, 60, 210}, 6);
  ExpectNear(d.centres[11], {20, 60, 210}, 11);
}

TEST_P(VideoWriterTest, DestructorFinishesTheFile) {
  const std::string path = Path("unclosed.mp4");
  {
    VideoWriter w(path, 128, 128, 25, GetParam());
    for (int i = 0; i < 3; ++i) w.AddFrame(Solid(128, 128, 0, 255, 0));
  }
  const Decoded d = Decode(path);
  EXPECT_EQ(d.centres.size(), 3u);
}

INSTANTIATE_TEST_SUITE_P(Codecs, VideoWriterTest, ::testing::Values(VideoCodec::kAuto, VideoCodec::kMpeg4),
                         [](const auto& info) { return info.param == VideoCodec::kAuto ? "Auto" : "Mpeg4"; });

TEST(VideoWriterErrorsTest, OddSizeIsRejectedWithFix) {
  const lcagent::testing::TempDir tmp;
  const std::string msg = ErrorOf([&] { VideoWriter w(tmp / "odd.mp4", 127, 128, 10); });
  EXPECT_THAT(msg, HasSubstr("127x128"));
  EXPECT_THAT(msg, HasSubstr("even"));
}

TEST(VideoWriterErrorsTest, UnwritablePathNamesPathAndDirectory) {
  const std::string path = "/nonexistent-lcagent-dir/sub/clip.mp4";
  const std::string msg = ErrorOf([&] { VideoWriter w(path, 64, 64, 10); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("does not exist"));
}

TEST(VideoWriterErrorsTest, WrongFrameSizeAndUseAfterCloseAreErrors) {
  const lcagent::testing::TempDir tmp;
  const std::string path = tmp / "sizes.mp4";
  VideoWriter w(path, 64, 64, 10);
  EXPECT_THAT(ErrorOf([&] { w.AddFrame(Solid(32, 64, 1, 2, 3)); }), HasSubstr("is 32x64, the video is 64x64"));
  w.AddFrame(Solid(64, 64, 1, 2, 3));  // a rejected frame does not poison the writer
  w.Close();
  w.Close();  // idempotent
  EXPECT_THAT(ErrorOf([&] { w.AddFrame(Solid(64, 64, 1, 2, 3)); }), HasSubstr("after Close"));
  EXPECT_EQ(Decode(path).centres.size(), 1u);
}

// A full disk mid-video: the error names the file and the reason, the video that was there before
// is untouched, and no temporary is left.
TEST(VideoWriterErrorsTest, AFullDiskNamesTheFileAndLeavesTheEarlierVideo) {
  const lcagent::testing::TempDir tmp;
  const std::string path = tmp / "full.mp4";
  {
    VideoWriter w(path, 64, 64, 10, VideoCodec::kMpeg4);
    w.AddFrame(Solid(64, 64, 1, 2, 3));
  }
  const auto before = std::filesystem::file_size(path);
  const std::string msg = lcagent::testing::ErrorUnderFileSizeLimit(30000, [&] {
    VideoWriter w(path, 256, 256, 10, VideoCodec::kMpeg4);
    std::uint32_t state = 1;
    for (int i = 0; i < 40; ++i) {  // noise: ~40 KB a frame, so the limit is hit within a frame or two
      RgbImage noise = Solid(256, 256, 0, 0, 0);
      for (auto& p : noise.pixels) p = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
      w.AddFrame(noise);
    }
    w.Close();
  });
  EXPECT_THAT(msg, HasSubstr("VideoWriter '" + path + "'"));
  EXPECT_THAT(msg, HasSubstr("File too large"));
  EXPECT_EQ(std::filesystem::file_size(path), before);
  EXPECT_EQ(Decode(path).centres.size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

}  // namespace
}  // namespace lcagent
