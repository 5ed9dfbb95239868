// How fast the environment alone runs, and what an env step costs against its parts: random-policy
// episodes on parallel envs (optionally rendering every observation), MuJoCo's raw mj_step on the
// very states those episodes pass through, and rendering alone on their observations. The
// reference figures of `lcagent bench env` and `bench train`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env/stack_env.h"

namespace lcagent {

// The work of one measurement: `steps` env steps of uniform random actions, in episodes that end
// at the env's horizon or success and reset as training's do, seeded from `seed` alone. Every
// thread of a measurement and every repeat runs exactly this work, so arms and repeats compare.
struct EnvWorkload {
  int64_t steps = 500;
  uint64_t seed = 0;
};

// What a measurement did and how long it took.
struct EnvThroughput {
  int64_t env_steps = 0;       // summed over the threads
  int64_t physics_steps = 0;
  int64_t resets = 0;
  double seconds = 0;          // wall clock of the whole measurement
  double env_rate() const { return seconds > 0 ? double(env_steps) / seconds : 0.0; }
  double physics_rate() const { return seconds > 0 ? double(physics_steps) / seconds : 0.0; }
};

// Runs `threads` envs at once (copies of `prototype`'s model, config and task), each doing
// `work`; with `render`, both default cameras are rendered at every reset and after every step
// (what the VLM would see). The clock starts once every env and renderer exists and stops when the
// last env is done. Throws lcagent::Error when rendering is asked for and EGL is unavailable.
EnvThroughput RunRandomEnvs(const StackEnv& prototype, int threads, const EnvWorkload& work, bool render);

// The states one env passes through doing `work`: the simulator after every `physics_every`-th
// mj_step (and after every teleport of the tool), as much as mj_step reads (qpos, qvel, act,
// ctrl, mocap, the solver's warm start, time and the grasp welds), and every observation as
// StackEnv::PhysicsState (what the renderer draws).
struct VisitedStates {
  std::vector<std::vector<double>> physics;
  std::vector<std::vector<double>> observations;
  int64_t env_steps = 0, physics_steps = 0;
};
VisitedStates RecordVisitedStates(const StackEnv& prototype, const EnvWorkload& work, int physics_every);

// Work timed call by call: `count` calls took `seconds` inside the timed calls, per thread.
struct TimedCalls {
  int64_t count = 0;           // summed over the threads
  double seconds = 0;          // the slowest thread's time inside the calls
  double rate() const { return seconds > 0 ? double(count) / seconds : 0.0; }
};

// MuJoCo's mj_step alone: `threads` threads at once, each on its own copy of the scene, putting
// the simulator into every recorded physics state in turn (untimed) and timing one mj_step there.
// The physics ceiling of the env on the states it really visits (a scene at rest steps faster).
TimedCalls RawStepOnStates(const StackEnv& prototype, const VisitedStates& states, int threads);
// Rendering alone: `threads` threads at once, each with its own renderer, drawing both default
// cameras of every recorded observation (the state set untimed). Throws lcagent::Error without EGL.
TimedCalls RenderOnStates(const StackEnv& prototype, const VisitedStates& states, int threads);

// Steps/s that Debian's mujoco-testspeed reports for `scene`, or -1 if it is not installed.
double TestspeedRate(const std::string& scene);

}  // namespace lcagent
