#include "env/embodiment.h"

#include <algorithm>
#include <cmath>

#include "core/assets.h"
#include "core/error.h"

namespace lcagent {

const std::vector<EmbodimentEntry>& AllEmbodiments() {
  static const std::vector<EmbodimentEntry> kRows = {
      {Embodiment::kTool, "tool", "stack_scene.xml", "the robot's suction tool (what the agent and its VLM see)"},
      {Embodiment::kHand, "hand", "hand_scene.xml", "a human hand with a forearm (never in the VLM's training data)"},
      {Embodiment::kGripper, "gripper", "gripper_scene.xml",
       "a two-jaw robot gripper drawn as boxes (never in the VLM's training data; the look the reading's settings "
       "are chosen on)"},
  };
  return kRows;
}

const EmbodimentEntry& EmbodimentOf(Embodiment e) {
  for (const EmbodimentEntry& row : AllEmbodiments())
    if (row.kind == e) return row;
  throw Error("embodiment without a row in AllEmbodiments()");
}

Embodiment ParseEmbodiment(std::string_view name) {
  std::string names;
  for (const EmbodimentEntry& row : AllEmbodiments()) {
    if (name == row.name) return row.kind;
    names += std::string(names.empty() ? "" : ", ") + row.name;
  }
  throw Error("unknown embodiment '" + std::string(name) + "'; use one of: " + names);
}

std::string EmbodimentScenePath(Embodiment e) { return AssetPath(EmbodimentOf(e).scene); }

GripPose::GripPose(const mjModel* scene) : model_(CopyModel(scene)) {
  const std::string open_suffix = "_open";
  for (int g = 0; g < model_->ngeom; ++g) {
    const char* n = mj_id2name(model_.get(), mjOBJ_GEOM, g);
    if (n == nullptr) continue;
    const std::string name(n);
    if (name.size() <= open_suffix.size() || name.compare(name.size() - open_suffix.size(), open_suffix.size(), open_suffix))
      continue;
    const std::string twin = name.substr(0, name.size() - open_suffix.size()) + "_closed";
    const int closed = mj_name2id(model_.get(), mjOBJ_GEOM, twin.c_str());
    if (closed < 0) throw Error("scene geom '" + name + "' has no twin '" + twin + "' to close towards");
    Pair p;
    p.open = g;
    p.closed = closed;
    for (int side = 0; side < 2; ++side) {
      const int id = side == 0 ? g : closed;
      std::copy_n(model_->geom_pos + 3 * id, 3, p.pos[side]);
      std::copy_n(model_->geom_quat + 4 * id, 4, p.quat[side]);
      std::copy_n(model_->geom_size + 3 * id, 3, p.size[side]);
    }
    model_->geom_group[closed] = 5;  // never drawn: the open geom stands for both
    model_->geom_rbound[g] = std::max(model_->geom_rbound[g], model_->geom_rbound[closed]);
    pairs_.push_back(p);
  }
}

const mjModel* GripPose::Pose(double grip) {
  const double t = std::clamp(grip, 0.0, 1.0);
  for (const Pair& p : pairs_) {
    mjtNum* pos = model_->geom_pos + 3 * p.open;
    mjtNum* quat = model_->geom_quat + 4 * p.open;
    mjtNum* size = model_->geom_size + 3 * p.open;
    for (int k = 0; k < 3; ++k) pos[k] = (1 - t) * p.pos[0][k] + t * p.pos[1][k];
    for (int k = 0; k < 3; ++k) size[k] = (1 - t) * p.size[0][k] + t * p.size[1][k];
    // Normalised linear interpolation of the orientations, on the short arc: plenty for drawing.
    double dot = 0;
    for (int k = 0; k < 4; ++k) dot += p.quat[0][k] * p.quat[1][k];
    const double sign = dot < 0 ? -1.0 : 1.0;
    for (int k = 0; k < 4; ++k) quat[k] = (1 - t) * p.quat[0][k] + t * sign * p.quat[1][k];
    mju_normalize4(quat);
  }
  return model_.get();
}

}  // namespace lcagent
