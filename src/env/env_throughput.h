// How fast the environment alone runs: random-policy episodes on parallel envs, optionally
// rendering every observation. The reference figure of `lcagent bench env` and `bench train`.
#pragma once

#include <cstdint>
#include <string>

#include "env/stack_env.h"

namespace lcagent {

struct EnvThroughput {
  int64_t env_steps = 0;       // summed over the threads
  int64_t physics_steps = 0;
  double seconds = 0;          // wall clock of the whole measurement
  double env_rate() const { return seconds > 0 ? double(env_steps) / seconds : 0.0; }
  double physics_rate() const { return seconds > 0 ? double(physics_steps) / seconds : 0.0; }
};

// Runs `threads` envs at once (copies of `prototype`'s model, config and task), each taking uniform
// random actions in episodes seeded from `seed` and the thread, until `seconds` have passed (each env at least one step when `seconds` > 0); with
// `render`, both of the default cameras are rendered at every reset and after every step (what the
// VLM would see). Throws lcagent::Error when rendering is asked for and EGL is unavailable.
EnvThroughput RunRandomEnvs(const StackEnv& prototype, int threads, double seconds, bool render, uint64_t seed);

// MuJoCo's raw mj_step rate on `prototype`'s scene at rest after a reset, for `seconds` (one
// thread, no env around it): the physics ceiling.
double RawStepRate(const StackEnv& prototype, double seconds);
// Steps/s that Debian's mujoco-testspeed reports for `scene`, or -1 if it is not installed.
double TestspeedRate(const std::string& scene);

}  // namespace lcagent
