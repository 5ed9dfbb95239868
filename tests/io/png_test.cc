#include "io/png.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stb_image_write.h>

#include "core/error.h"
#include "error_of.h"
#include "temp_dir.h"
#include "test_image.h"
#include "io/image_ops.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;

// A fresh directory under the test temp dir, removed at the end of the test.
class PngTest : public ::testing::Test {
 protected:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  const lcagent::testing::TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

using testing::Pattern;

using lcagent::testing::ErrorOf;

TEST_F(PngTest, RoundTripIsExact) {
  const RgbImage img = Pattern(37, 19);  // odd sizes catch stride mistakes
  WritePng(Path("a.png"), img);
  const RgbImage back = ReadPng(Path("a.png"));
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 19);
  EXPECT_EQ(back.pixels, img.pixels);
}

TEST_F(PngTest, GreyAndAlphaPngsAreReadAsRgb) {
  const uint8_t grey[4] = {0, 80, 160, 255};  // 2x2, one channel
  ASSERT_NE(stbi_write_png(Path("g.png").c_str(), 2, 2, 1, grey, 2), 0);
  const RgbImage g = ReadPng(Path("g.png"));
  ASSERT_EQ(g.pixels.size(), 12u);
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(g.pixels[i * 3 + c], grey[i]);
  const uint8_t rgba[8] = {10, 20, 30, 0, 40, 50, 60, 255};  // 2x1, alpha dropped (not blended)
  ASSERT_NE(stbi_write_png(Path("a.png").c_str(), 2, 1, 4, rgba, 8), 0);
  EXPECT_THAT(ReadPng(Path("a.png")).pixels, ::testing::ElementsAre(10, 20, 30, 40, 50, 60));
}

TEST_F(PngTest, MissingDirectoryNamesPathAndDirectory) {
  const std::string path = Path("no/such/dir/a.png");
  const std::string msg = ErrorOf([&] { WritePng(path, Pattern(4, 4)); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("does not exist"));
}

TEST_F(PngTest, PathThatIsADirectoryIsUnwritable) {
  const std::string msg = ErrorOf([&] { WritePng(dir_.string(), Pattern(4, 4)); });
  EXPECT_THAT(msg, HasSubstr(dir_.string()));
  EXPECT_THAT(msg, HasSubstr("cannot open for writing"));
}

TEST_F(PngTest, InconsistentImageIsRejectedBeforeWriting) {
  RgbImage img = Pattern(4, 4);
  img.pixels.pop_back();
  EXPECT_THAT(ErrorOf([&] { WritePng(Path("bad.png"), img); }), HasSubstr("needs 48 RGB bytes but holds 47"));
  EXPECT_FALSE(std::filesystem::exists(Path("bad.png")));
}

TEST_F(PngTest, TruncatedFileGivesTruncatedError) {
  WritePng(Path("a.png"), Pattern(64, 64));
  const auto size = std::filesystem::file_size(Path("a.png"));
  // Cut inside the image data, and just before the end (only IEND missing).
  for (const auto cut : {size / 2, size - 6}) {
    std::filesystem::copy_file(Path("a.png"), Path("cut.png"), std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(Path("cut.png"), cut);
    const std::string msg = ErrorOf([&] { ReadPng(Path("cut.png")); });
    EXPECT_THAT(msg, HasSubstr(Path("cut.png"))) << "cut at " << cut;
    EXPECT_THAT(msg, HasSubstr("truncated")) << "cut at " << cut;
  }
}

TEST_F(PngTest, FlippedByteGivesCrcError) {
  WritePng(Path("a.png"), Pattern(16, 16));
  std::fstream f(Path("a.png"), std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(40);  // inside the first IDAT (after signature 8 + IHDR 25)
  f.put('\x55');
  f.close();
  EXPECT_THAT(ErrorOf([&] { ReadPng(Path("a.png")); }), HasSubstr("CRC mismatch"));
}

TEST_F(PngTest, NonPngAndMissingFilesAreNamed) {
  std::ofstream(Path("text.png")) << "hello, not an image";
  EXPECT_THAT(ErrorOf([&] { ReadPng(Path("text.png")); }), HasSubstr("not a PNG"));
  const std::string missing = Path("missing.png");
  const std::string msg = ErrorOf([&] { ReadPng(missing); });
  EXPECT_THAT(msg, HasSubstr(missing));
  EXPECT_THAT(msg, HasSubstr("No such file"));
}

TEST(ImageOpsTest, TileHorizontallyPlacesViewsSideBySide) {
  const RgbImage left = Pattern(3, 2);
  RgbImage right(2, 3);
  for (auto& v : right.pixels) v = 200;
  const RgbImage tiled = TileHorizontally({left, right});
  ASSERT_EQ(tiled.width, 5);
  ASSERT_EQ(tiled.height, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(tiled.at(x, y)[c], left.at(x, y)[c]);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(tiled.at(1, 2)[c], 0) << "padding below the shorter view is black";
  for (int y = 0; y < 3; ++y)
    for (int x = 3; x < 5; ++x) EXPECT_EQ(tiled.at(x, y)[0], 200);
  EXPECT_THROW(TileHorizontally({}), Error);
}

TEST(ImageOpsTest, UpscaleRepeatsEachPixel) {
  const RgbImage img = Pattern(3, 2);
  const RgbImage big = Upscale(img, 3);
  ASSERT_EQ(big.width, 9);
  ASSERT_EQ(big.height, 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(big.at(x, y)[c], img.at(x / 3, y / 3)[c]) << x << "," << y;
  EXPECT_EQ(Upscale(img, 1).pixels, img.pixels);
  EXPECT_THROW(Upscale(img, 0), Error);
}

}  // namespace
}  // namespace lcagent
