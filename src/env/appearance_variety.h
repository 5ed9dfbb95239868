// Training-time variety of the robot's look for the VLM's data (`lcagent vlm-data --variety`):
// the tool's colour, size and shape among simple primitives, the lights and the camera poses,
// drawn per sample; with `--holders`, a share of the varied samples draws a procedural holder in
// place of the tool: a palm-sized plate or block over the held cube, a row of thick "fingers"
// (some hanging over the cube's sides, some reaching out) with at times one opposite, an arm of
// random thickness entering from a random side, at times a sleeve, in random colours (skin-like
// among them), from the scene's twelve holder_* geoms. It never draws a hand: the hand
// (env/embodiment.h) is the held-out embodiment that imitation is measured on, and the point is to
// make the VLM read the cubes under any bulk rather than the tool's exact look, not to show it the
// test embodiment.
//
// Only the drawing changes: a copy of the scene's model is edited and the sample's physics state is
// copied into scratch data with the copy's cameras and lights recomputed, so captions (from the
// simulator's state) stay the truth of the picture.
#pragma once

#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

#include "env/mj_handles.h"

namespace lcagent {

// Ranges of the drawn look (multipliers are of the scene's own values).
struct AppearanceRanges {
  double fraction = 0.75;            // samples drawn with a varied look; the rest look as the scene
  double max_saturation = 0.6;       // tool colours: any hue, saturation <= this, value in [0.3, 1]
  double suction_scale_max = 4.0;    // suction cup radius x [1, max]
  double rod_scale_max = 5.0;        // rod radius x [1, max]
  double rod_tilt_max_deg = 45.0;    // the rod leans this far from vertical, any direction
  double light_jitter = 0.3;         // key light position +- (m), diffuse x [1 - j, 1 + j]
  double camera_jitter = 0.03;       // camera position +- (m) per axis
  double fovy_jitter_deg = 2.0;      // camera field of view +- (deg)
  // Share of the varied samples drawn with a holder instead of the tool (0: the tool only, the
  // draws of a file made before holders existed). Drawn from a stream of its own, so the tool's
  // draws of the other samples do not change with it.
  double holder_fraction = 0.0;
};

// The scene's holder geoms (holder_0 ... holder_<kHolderGeoms - 1>).
inline constexpr int kHolderGeoms = 12;

// Draws looks for one scene; one per renderer thread (it owns a model copy and scratch data).
class AppearanceVariety {
 public:
  // `scene` must have the stacking scene's names (geoms suction and tool_rod, light key, cameras
  // front_left and front_right, and holder_* when ranges.holder_fraction > 0); throws
  // lcagent::Error naming the missing one.
  explicit AppearanceVariety(const mjModel* scene, AppearanceRanges ranges = {});
  // Draws the look of `seed` (deterministic in it) and returns the model to render `Data()` with,
  // `Data()` being `d`'s state under that look. With probability 1 - fraction the look is the scene's.
  const mjModel* Apply(const mjData* d, uint64_t seed);
  // The scratch data of the last Apply.
  const mjData* Data() const { return data_.get(); }
  // Whether the last Apply varied the look, and whether it drew a holder.
  bool varied() const { return varied_; }
  bool holder() const { return holder_; }

 private:
  void Restore();
  void DrawHolder(uint64_t seed);

  AppearanceRanges ranges_;
  MjModelPtr model_, original_;
  MjDataPtr data_;
  int suction_ = -1, rod_ = -1, light_ = -1, cameras_[2] = {-1, -1}, tool_body_ = -1;
  int holders_[kHolderGeoms] = {};
  std::vector<int> drawn_geoms_;  // the geoms a look may change (tool and holders): Restore's list
  bool varied_ = false, holder_ = false;
};

}  // namespace lcagent
