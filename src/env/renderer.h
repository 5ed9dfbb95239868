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
  // `slot` picks one of the machine's EGL displays (slot modulo their count; give parallel
  // renderers consecutive slots): Mesa's llvmpipe rasterises one frame at a time per display (a
  // lock in its screen, held while the calling thread rasterises), so renderers on parallel
  // threads scale only on different displays (`lcagent bench env`: 1.32x on 2 threads on one
  // display, 1.90x on two). A display other than the first is taken only when its GL renderer is
  // the first one's, so every slot draws the same pixels; otherwise the slot shares the first.
  Renderer(const mjModel* model, RenderConfig config = {}, int slot = 0);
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
  // The GL version string of its context, e.g. "4.5 (Core Profile) Mesa 22.3.6" (the Mesa version
  // a report records).
  std::string GlVersion();
  // Which display this renderer draws on: 0 the first, k > 0 the k-th other one (see the constructor).
  int display_index() const { return display_index_; }

 private:
  struct Egl;
  RenderConfig config_;
  std::unique_ptr<Egl> egl_;
  std::vector<int> camera_ids_;
  int display_index_ = 0;
  mjvScene scene_;
  mjvOption option_;
  mjrContext context_;
};

}  // namespace lcagent
