// Who acts in the basket: the robot's suction tool, a human hand (the demonstrator of the
// imitation videos; the VLM never trains on it), or a two-jaw gripper (a second held-out look, on
// which the reading's settings are chosen so that the hand is measured with settings it never
// influenced). One row per embodiment; the scenes share the basket, cubes, cameras and the contact
// geometry of a grasp, so a pick or place is the same physics in each and only the pixels differ.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <mujoco/mujoco.h>

#include "env/mj_handles.h"

namespace lcagent {

enum class Embodiment { kTool, kHand, kGripper };

// One embodiment's row.
struct EmbodimentEntry {
  Embodiment kind;
  const char* name;         // flag value: "tool", "hand", "gripper"
  const char* scene;        // scene file under assets/
  const char* description;  // one line for --help
};

// Every embodiment, in flag order.
const std::vector<EmbodimentEntry>& AllEmbodiments();
// The row of an embodiment.
const EmbodimentEntry& EmbodimentOf(Embodiment e);
// Parses a flag value; throws lcagent::Error listing the accepted names.
Embodiment ParseEmbodiment(std::string_view name);
// The absolute path of an embodiment's scene file (core/assets.h).
std::string EmbodimentScenePath(Embodiment e);

// A copy of a scene's model for drawing a hand's or gripper's grip between open (0) and closed (1).
// The hand's fingers and the gripper's jaws come in pairs of geoms "<name>_open" / "<name>_closed"; Pose draws the open one moved
// (position, orientation and length interpolated) towards its closed twin and hides the twin
// (geom group 5, which cameras do not draw). A scene without such pairs (the tool's) is drawn as is.
class GripPose {
 public:
  explicit GripPose(const mjModel* scene);
  // The model to render with, posed at `grip` in [0, 1] (clamped).
  const mjModel* Pose(double grip);
  // Finger pairs found (0 for the tool).
  int pairs() const { return static_cast<int>(pairs_.size()); }

 private:
  struct Pair {
    int open = -1, closed = -1;
    mjtNum pos[2][3], quat[2][4], size[2][3];
  };
  MjModelPtr model_;
  std::vector<Pair> pairs_;
};

}  // namespace lcagent
