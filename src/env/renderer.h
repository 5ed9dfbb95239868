// Headless camera rendering of a MuJoCo scene through EGL (no window, no X server).
//
// Each Renderer owns an EGL context and MuJoCo's GPU-side context. A context is current on one
// thread at a time: Render() makes it current on the calling thread, so one Renderer per actor
// thread is the rule. On Mesa the surfaceless platform is used (EGL_PLATFORM=surfaceless,
// llvmpipe), on a GPU machine the device platform (NVIDIA's EGL); EGL_PLATFORM, when set, wins.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "core/image.h"

namespace lcagent {

// What to render and how.
struct RenderConfig {
  int width = 128;   // RGB-Stacking's camera size
  int height = 128;
  std::vector<std::string> cameras = {"front_left", "front_right"};
  bool shadows = false;      // ~9x slower on llvmpipe, so off unless asked for
  bool reflections = false;
  bool skybox = false;
};

// Renders the configured cameras of a model.
class Renderer {
 public:
  // Creates the EGL and MuJoCo contexts for `model`. Throws lcagent::Error naming the failing EGL
  // call and the fix when no EGL driver is available, or a camera name is unknown.
  Renderer(const mjModel* model, RenderConfig config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One image per configured camera, in config order. `data` is read, not changed (MuJoCo's
  // scene update takes a non-const pointer but only reads the simulation state).
  std::vector<RgbImage> Render(const mjModel* model, const mjData* data);

  // Detaches the context from the calling thread, so that another thread may render next
  // (EGL refuses a context that is still current on a different thread, even a finished one).
  void Release();

  // Settings.
  const RenderConfig& config() const { return config_; }
  // The EGL vendor string, e.g. "Mesa Project" (for logs and benchmarks).
  std::string Vendor() const;

 private:
  struct Egl;
  RenderConfig config_;
  std::unique_ptr<Egl> egl_;
  std::vector<int> camera_ids_;
  mjvScene scene_;
  mjvOption option_;
  mjrContext context_;
};

}  // namespace lcagent
