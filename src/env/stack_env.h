// StackEnv: the basket with three cubes and a suction tool, driven by pick/place actions.
//
// An action is an (x, y) point of the workspace. With the gripper empty it is a *pick*: the tool
// travels above (x, y), descends until it touches something, grasps the topmost object touched
// (suction weld) and lifts. Holding an object it is a *place*: the tool carries it above (x, y),
// descends until the object touches something, releases it and lets physics settle. Descent,
// grasp, release and settling are real physics; travel in free space above the objects is
// kinematic (teleport) because nothing can be hit there, which is where the time goes otherwise.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "core/task.h"
#include "env/annotator.h"
#include "env/mj_handles.h"
#include "env/world_state.h"

namespace lcagent {

// Half the side of a cube (m): the scene's 5 cm cubes (assets/stack_scene.xml, class "cube").
inline constexpr double kCubeHalf = 0.025;

// Scene and episode settings of a StackEnv.
struct StackEnvConfig {
  std::string scene_path;          // MJCF file; empty: assets/stack_scene.xml
  double workspace_half = 0.17;    // actions lie in [-h, h] x [-h, h] (m), basket centre at 0; see README
  double spawn_half = 0.12;        // cube centres spawn in [-s, s]^2 at reset
  double min_spawn_distance = 0.075;  // between cube centres at reset (m)
  int horizon = 10;                // env steps per episode
  double rest_height = 0.16;       // tool height between steps, so cameras see it and what it holds (m)
  double descend_speed = 0.5;      // m/s while descending with physics
  double lift_speed = 1.0;         // m/s while lifting with physics
  int max_settle_steps = 400;      // physics steps allowed for objects to come to rest
  OnTopRule on_top;                // thresholds of the "X on Y" rule
};

// The field list of StackEnvConfig (core/config_fields.h): the "env" object of a run's config.json.
template <class V>
void VisitFields(StackEnvConfig& c, V&& v) {
  v("scene_path", c.scene_path, "MJCF file; empty: assets/stack_scene.xml");
  v("workspace_half", c.workspace_half, "actions lie in [-h, h] x [-h, h] (m), basket centre at 0");
  v("spawn_half", c.spawn_half, "cube centres spawn in [-s, s]^2 at reset (m)");
  v("min_spawn_distance", c.min_spawn_distance, "between cube centres at reset (m)");
  v("horizon", c.horizon, "env steps per episode");
  v("rest_height", c.rest_height, "tool height between steps (m)");
  v("descend_speed", c.descend_speed, "m/s while descending with physics");
  v("lift_speed", c.lift_speed, "m/s while lifting with physics");
  v("max_settle_steps", c.max_settle_steps, "physics steps allowed for objects to come to rest");
  v("on_top", c.on_top, "thresholds of the \"X on Y\" rule");
}

// An action: a point of the workspace (m).
struct Action {
  double x = 0;
  double y = 0;
};

// What one env step did.
enum class Primitive { kPickNothing, kPick, kPlace };

// Result of Step.
struct StepResult {
  double reward = 0;     // sparse: 1 when the task is solved after this step
  bool done = false;     // solved, or the horizon is reached
  bool solved = false;   // the task's success predicate holds
  Primitive primitive = Primitive::kPickNothing;
  int physics_steps = 0;  // mj_step calls this env step took
};

// A saved episode state of a StackEnv (physics, grasp and episode counters), for restarts.
struct EnvSnapshot {
  std::shared_ptr<mjData> data;
  std::array<mjtByte, kNumColors> weld_active{};
  std::vector<mjtNum> weld_data;
  WorldState state;
  Vec3 held_offset{};
  int steps = 0;
  bool done = false;
};

// One stacking environment; owns its model copy and data (not thread-safe; one per thread).
class StackEnv {
 public:
  // Loads the scene from config.scene_path (or the default asset).
  StackEnv(StackEnvConfig config, Task task);
  // Copies a compiled scene (cheaper than compiling again for parallel envs).
  StackEnv(const mjModel* scene, StackEnvConfig config, Task task);

  // Places the cubes at random non-overlapping poses (deterministic in `seed`) and starts an episode.
  const WorldState& Reset(uint64_t seed);

  // Executes one pick or place. Throws lcagent::Error for an action outside the workspace or a
  // step after the episode ended.
  StepResult Step(const Action& action);

  // The current scene facts (as of the end of the last env step or reset).
  const WorldState& state() const { return state_; }
  // The scene facts of the physics state right now, also inside a step (a physics observer's
  // frame): positions, contacts of the last physics step, and the held object.
  WorldState ObserveState() const;
  // The task whose success ends the episode.
  const Task& task() const { return task_; }
  // Changes the task (takes effect at the next step's success check).
  void set_task(Task task) { task_ = std::move(task); }
  // Env steps taken in this episode.
  int steps() const { return steps_; }
  // True when the episode ended (success or horizon).
  bool done() const { return done_; }
  // Settings.
  const StackEnvConfig& config() const { return config_; }
  // Physics model and data, for rendering.
  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  // Physics steps since construction (for speed accounting).
  int64_t total_physics_steps() const { return total_physics_steps_; }
  // True when (x, y) lies in the action workspace.
  bool InWorkspace(const Action& a) const;
  // Saves the current state (deep copy).
  EnvSnapshot Snapshot() const;
  // Returns to a saved state of this env or of another env of the same scene.
  void Restore(const EnvSnapshot& snapshot);
  // The full physics state as flat doubles, enough to put the simulator back exactly (the
  // lifelong store keeps one per observation, so any observation can be re-rendered later):
  //   qpos (nq), qvel (nv), act (na), mocap_pos (3 nmocap), mocap_quat (4 nmocap),
  //   grasp weld active (3), weld eq_data (3 x mjNEQDATA), held offset (3), held (1), time (1).
  // Every env step ends at rest with mj_forward, so restoring this and running mj_forward again
  // gives the same positions, contacts and pixels (tested bit for bit).
  std::vector<double> PhysicsState() const;
  // Length of PhysicsState() for this scene.
  int PhysicsStateSize() const;
  // Puts the simulator into a state of PhysicsState (of this scene: the length is checked, an
  // error names both lengths) and recomputes the scene facts. The episode counters stay.
  void SetPhysicsState(const std::vector<double>& state);
  // Throws lcagent::Error naming the action and the workspace when it lies outside.
  void CheckAction(const Action& a) const;
  // Calls `observer` every `every` physics steps and after every teleport (for videos of the motion
  // inside a step); an empty function switches it off.
  void set_physics_observer(std::function<void(const mjModel*, const mjData*)> observer, int every = 10);

 private:
  void Init();
  void Pick(double x, double y, StepResult& r);
  void Place(double x, double y, StepResult& r);
  void PhysicsStep(StepResult& r);
  void SetTool(const Vec3& p);
  Vec3 Tool() const;
  void TeleportTool(const Vec3& p);
  double ClearanceHeight(double x, double y, double radius, int ignore) const;
  void Grasp(int object);
  void Release();
  void Settle(StepResult& r);
  void UpdateState() { state_ = ObserveState(); }
  bool TouchesSomething(int geom, int ignore_geom) const;

  StackEnvConfig config_;
  Task task_;
  MjModelPtr model_;
  MjDataPtr data_;
  WorldState state_;
  int steps_ = 0;
  bool done_ = false;
  int64_t total_physics_steps_ = 0;

  // Ids resolved once from the scene's names.
  int tool_mocap_ = -1, suction_geom_ = -1;
  int body_[kNumColors]{}, geom_[kNumColors]{}, qpos_[kNumColors]{}, dof_[kNumColors]{},
      weld_[kNumColors]{};
  std::vector<bool> is_basket_geom_;
  std::function<void(const mjModel*, const mjData*)> observer_;
  int observer_every_ = 10;
  // Held object's pose in the tool frame (the tool never rotates).
  Vec3 held_offset_{};
};

}  // namespace lcagent
