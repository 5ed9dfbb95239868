// The physical facts of a stacking scene that predicates, captions and the policy read.
// Pure data, no MuJoCo: tests build these by hand.
#pragma once

#include <array>
#include <vector>

#include "core/color.h"

namespace lcagent {

// A 3-vector in metres (world frame: z up, basket floor at z = 0, basket centre at x = y = 0).
using Vec3 = std::array<double, 3>;
// A unit quaternion (w, x, y, z), MuJoCo's order.
using Quat = std::array<double, 4>;

// No object is held.
inline constexpr int kNothingHeld = -1;

// One object's pose and what it touches.
struct ObjectState {
  Vec3 pos{};                              // centre of the cube
  Quat quat{1, 0, 0, 0};                   // orientation
  std::array<bool, kNumColors> touches{};  // touches[j]: in contact with object j
  bool touches_basket = false;             // in contact with the basket floor or a wall
  bool touches_tool = false;               // in contact with the suction tool
};

// The whole scene: objects indexed by ColorIndex, the tool, and the held object.
struct WorldState {
  std::array<ObjectState, kNumColors> objects{};
  Vec3 tool_pos{};
  int held = kNothingHeld;  // ColorIndex of the welded object, or kNothingHeld

  const ObjectState& object(Color c) const { return objects[ColorIndex(c)]; }
  ObjectState& object(Color c) { return objects[ColorIndex(c)]; }
};

// Length of the state vector the policy reads.
inline constexpr int kStateSize = 15;

// State vector layout (floats):
//   index  0- 2  red object position   (x, y, z)
//   index  3- 5  green object position (x, y, z)
//   index  6- 8  blue object position  (x, y, z)
//   index  9-11  end-effector position (x, y, z)
//   index 12-14  held object, one-hot  (red, green, blue); all zero when nothing is held
std::array<float, kStateSize> StateVector(const WorldState& s);

// Marks objects a and b as touching each other (both directions).
void SetTouching(WorldState& s, Color a, Color b, bool touching = true);

}  // namespace lcagent
