// Varied scenes for the VLM's training data: random layouts, held objects, stacks of two and three,
// and near-misses (an object beside, or hanging over the edge of, another), all produced by
// scripted pick/place actions with real physics, so images and captions match what the agent sees.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "env/stack_env.h"

namespace lcagent {

// How a scene was made.
enum class SceneKind {
  kRandomLayout,    // a fresh reset
  kHeld,            // one object in the gripper
  kStackTwo,        // X on Y
  kStackTwoHeld,    // X on Y, the third object in the gripper
  kStackThree,      // Z on X on Y
  kBeside,          // X put down right next to Y (touching or nearly)
  kOverhang,        // X put down half over Y's edge (tips, leans or slides off)
  kRandomPolicy,    // 1-6 uniform random actions after a reset
  kHeldInMotion,    // a moment of a pick and place while X is held clear of everything: lifting
                    // off, carried, lowered towards Y (not in the default mix)
};

// Number of scene kinds.
inline constexpr int kNumSceneKinds = 9;

// Name of a kind ("stack_two", ...).
std::string SceneKindName(SceneKind k);

// The kind of sample `index` of a dataset with seed `seed` (a fixed mix that gives every caption
// positives; the mix of files made before kHeldInMotion existed). With `in_motion` > 0 that share
// of the samples, drawn from a stream of its own, is kHeldInMotion instead.
SceneKind SceneKindFor(uint64_t seed, uint64_t index, double in_motion = 0.0);

// Parses a kind name ("random_policy", ...); throws lcagent::Error listing the names.
SceneKind ParseSceneKind(const std::string& name);

// Builds scenes in its own env (one sampler per thread).
class SceneSampler {
 public:
  // Copies the compiled scene.
  SceneSampler(const mjModel* scene, StackEnvConfig config);
  // Produces a scene of `kind` from `seed`; the env then holds it (model()/data() for rendering).
  const WorldState& Sample(SceneKind kind, uint64_t seed);
  // The env holding the last scene.
  const StackEnv& env() const { return env_; }

 private:
  void PickAt(Color c);
  void PlaceNear(Color support, double dx, double dy);
  StackEnv env_;
};

}  // namespace lcagent
