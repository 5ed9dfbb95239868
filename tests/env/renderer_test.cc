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

// The lifelong store keeps StackEnv::PhysicsState per observation so that any observation can be
// re-rendered later: a fresh env put into a stored state renders the same bytes and reads the same
// scene facts, holding a cube (the weld) and after a place alike.
TEST(RendererTest, AStoredPhysicsStateReRendersBitForBit) {
  StackEnv env({}, StackTask(Color::kRed, Color::kBlue));
  const WorldState s0 = env.Reset(5);
  Renderer renderer(env.model());
  std::vector<std::vector<double>> states = {env.PhysicsState()};
  std::vector<std::vector<RgbImage>> images = {renderer.Render(env.model(), env.data())};
  env.Step({s0.object(Color::kRed).pos[0], s0.object(Color::kRed).pos[1]});
  ASSERT_EQ(env.state().held, ColorIndex(Color::kRed));
  states.push_back(env.PhysicsState());
  images.push_back(renderer.Render(env.model(), env.data()));
  const WorldState held = env.state();
  env.Step({env.state().object(Color::kBlue).pos[0], env.state().object(Color::kBlue).pos[1]});
  states.push_back(env.PhysicsState());
  images.push_back(renderer.Render(env.model(), env.data()));
  const WorldState placed = env.state();
  ASSERT_EQ(int(states[0].size()), env.PhysicsStateSize());

  StackEnv fresh({}, StackTask(Color::kRed, Color::kBlue));
  fresh.Reset(99);  // elsewhere first
  Renderer other(fresh.model());
  for (int i : {2, 0, 1}) {  // out of order: nothing carries over from the previous state
    fresh.SetPhysicsState(states[std::size_t(i)]);
    const auto again = other.Render(fresh.model(), fresh.data());
    for (std::size_t cam = 0; cam < again.size(); ++cam) {
      EXPECT_EQ(again[cam].pixels, images[std::size_t(i)][cam].pixels) << "state " << i << " camera " << cam;
    }
    const std::vector<double> back = fresh.PhysicsState();
    ASSERT_EQ(back.size(), states[std::size_t(i)].size());
    // Equal to the last bits but for a quaternion that mj_forward renormalises (pixels are exact).
    for (std::size_t k = 0; k < back.size(); ++k) EXPECT_NEAR(back[k], states[std::size_t(i)][k], 1e-12) << "state " << i << " entry " << k;
  }
  EXPECT_EQ(fresh.state().held, held.held);
  fresh.SetPhysicsState(states[2]);
  EXPECT_TRUE(TaskSolved(StackTask(Color::kRed, Color::kBlue), fresh.state()));
  EXPECT_EQ(fresh.state().object(Color::kRed).touches, placed.object(Color::kRed).touches);
  // A state of another length is refused, naming both lengths.
  std::vector<double> short_state(states[0].begin(), states[0].end() - 1);
  try {
    fresh.SetPhysicsState(short_state);
    FAIL() << "a short state was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(env.PhysicsStateSize())), std::string::npos) << e.what();
  }
}

// Parallel renderers take different displays where the machine has several that draw alike (Mesa:
// the surfaceless platform and the software device), and every slot draws the same pixels: an
// episode's images must not depend on which actor ran it.
TEST(RendererTest, EverySlotDrawsTheSamePixels) {
  StackEnv env({}, StackTask(Color::kRed, Color::kBlue));
  env.Reset(3);
  std::vector<std::vector<RgbImage>> images;
  std::vector<int> displays;
  for (int slot = 0; slot < 3; ++slot) {
    Renderer r(env.model(), {}, slot);
    images.push_back(r.Render(env.model(), env.data()));
    displays.push_back(r.display_index());
  }
  EXPECT_EQ(displays[0], 0);
  RecordProperty("displays_of_slots_1_2", std::to_string(displays[1]) + "," + std::to_string(displays[2]));
  for (int slot = 1; slot < 3; ++slot) {
    ASSERT_EQ(images[slot].size(), images[0].size());
    for (size_t v = 0; v < images[0].size(); ++v) EXPECT_EQ(images[slot][v].pixels, images[0][v].pixels) << slot;
  }
}

// The second camera reuses the first one's scene update: its image equals that camera rendered alone.
TEST(RendererTest, EachCameraDrawsAsIfRenderedAlone) {
  StackEnv env({}, StackTask(Color::kRed, Color::kBlue));
  env.Reset(5);
  Renderer both(env.model());
  const std::vector<RgbImage> two = both.Render(env.model(), env.data());
  RenderConfig right;
  right.cameras = {"front_right"};
  Renderer alone(env.model(), right);
  const std::vector<RgbImage> one = alone.Render(env.model(), env.data());
  ASSERT_EQ(two.size(), 2u);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(two[1].pixels, one[0].pixels);
  EXPECT_NE(two[0].pixels, two[1].pixels);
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
