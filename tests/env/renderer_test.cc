#include "env/renderer.h"

#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "env/stack_env.h"

namespace lcagent {
namespace {

// Counts pixels whose colour is dominated by channel `c` (0 red, 1 green, 2 blue).
int CountDominant(const RgbImage& img, int c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.at(x, y);
      const int others = std::max(p[(c + 1) % 3], p[(c + 2) % 3]);
      n += p[c] > 80 && p[c] > 2 * others;
    }
  return n;
}

// Mean row of the pixels dominated by channel c.
double MeanRow(const RgbImage& img, int c) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.at(x, y);
      if (p[c] > 80 && p[c] > 2 * std::max(p[(c + 1) % 3], p[(c + 2) % 3])) sum += y, ++n;
    }
  return n ? sum / n : -1;
}

TEST(RendererTest, BothCamerasSeeAllThreeCubes) {
  StackEnv env({}, GraspTask(Color::kRed));
  env.Reset(1);
  Renderer renderer(env.model());
  const auto images = renderer.Render(env.model(), env.data());
  ASSERT_EQ(images.size(), 2u);
  for (const RgbImage& img : images) {
    EXPECT_EQ(img.width, 128);
    EXPECT_EQ(img.height, 128);
    for (int c = 0; c < 3; ++c) EXPECT_GT(CountDominant(img, c), 20) << "colour channel " << c;
  }
  EXPECT_NE(images[0].pixels, images[1].pixels) << "two different viewpoints";
}

TEST(RendererTest, ImagesAreDeterministicAndFollowTheState) {
  StackEnv env({}, GraspTask(Color::kRed));
  const WorldState s = env.Reset(2);
  Renderer renderer(env.model());
  const auto before = renderer.Render(env.model(), env.data());
  EXPECT_EQ(before[0].pixels, renderer.Render(env.model(), env.data())[0].pixels);
  env.Step({s.object(Color::kRed).pos[0], s.object(Color::kRed).pos[1]});
  const auto after = renderer.Render(env.model(), env.data());
  // The lifted red cube appears higher in the image (smaller row index).
  EXPECT_LT(MeanRow(after[0], 0), MeanRow(before[0], 0) - 5);
}

TEST(RendererTest, UnknownCameraIsAClearError) {
  StackEnv env({}, GraspTask(Color::kRed));
  RenderConfig cfg;
  cfg.cameras = {"front_left", "ceiling"};
  try {
    Renderer r(env.model(), cfg);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ceiling"), std::string::npos);
  }
}

}  // namespace
}  // namespace lcagent

namespace lcagent {
namespace {

TEST(RendererThreadTest, ReleasedRendererWorksOnAnotherThread) {
  StackEnv env({}, GraspTask(Color::kRed));
  env.Reset(1);
  Renderer renderer(env.model());
  renderer.Release();  // the constructor leaves the context current on this thread
  std::vector<RgbImage> a, b;
  std::thread([&] {
    a = renderer.Render(env.model(), env.data());
    renderer.Release();
  }).join();
  std::thread([&] { b = renderer.Render(env.model(), env.data()); }).join();
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(a[0].pixels, b[0].pixels);
}

}  // namespace
}  // namespace lcagent
